# Runs tests/scripts/mpi_scene.lua on one rank and under mpirun on RANKS
# ranks, then compares every file it wrote with h5diff (exact: every
# dataset and attribute must match bit for bit), and the values the script
# printed on lines "probe ..." (sim:potential_at, sim:bond_current), and the
# SPICE decks it exported.
#   cmake -DOHMDEM=... -DMPIEXEC=... -DH5DIFF=... -DSCRIPT=... -DRANKS=k -DWORKDIR=... -P compare_ranks.cmake
set(one ${WORKDIR}/mpi_scene_one_for_${RANKS})
set(many ${WORKDIR}/mpi_scene_${RANKS}_ranks)
execute_process(COMMAND ${OHMDEM} ${SCRIPT} out=${one} RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "one rank failed (${code}):\n${text}")
endif()
string(REGEX MATCHALL "probe [^\n]*" probes_one "${text}")
execute_process(COMMAND ${MPIEXEC} -np ${RANKS} --oversubscribe ${OHMDEM} ${SCRIPT} out=${many}
  RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "${RANKS} ranks failed (${code}):\n${text}")
endif()
message("${text}")
string(REGEX MATCHALL "probe [^\n]*" probes_many "${text}")
if(NOT probes_one OR NOT probes_one STREQUAL probes_many)
  message(FATAL_ERROR "the values read back differ:\n1 rank: ${probes_one}\n${RANKS} ranks: ${probes_many}")
endif()
foreach(file explicit series resumed implicit steady small pulled)
  execute_process(COMMAND ${H5DIFF} ${one}_${file}.h5 ${many}_${file}.h5 RESULT_VARIABLE code OUTPUT_VARIABLE diff)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${file}: the files of 1 and ${RANKS} ranks differ:\n${diff}")
  endif()
endforeach()
# The SPICE decks, but for the line naming each one's raw file.
foreach(run one many)
  file(READ ${${run}}_deck.cir deck_${run})
  string(REGEX REPLACE "\nwrite [^\n]*" "" deck_${run} "${deck_${run}}")
endforeach()
if(NOT deck_one STREQUAL deck_many)
  message(FATAL_ERROR "the SPICE decks of 1 and ${RANKS} ranks differ")
endif()
message("files of 1 and ${RANKS} ranks: identical")
