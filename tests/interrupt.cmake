# Interrupts a long run with SIGNAL after a second (coreutils timeout), then
# checks: a non-zero exit and the interruption message, and an output file
# that ohm.load reads back with its steps (h5ls lists /steps).
#   cmake -DOHMDEM=... -DH5LS=... -DSIGNAL=INT|TERM -DS=tests/scripts -DWORKDIR=... -P interrupt.cmake
set(out ${WORKDIR}/interrupted_${SIGNAL}.h5)
file(REMOVE ${out})
execute_process(COMMAND timeout --preserve-status -s ${SIGNAL} 2 ${OHMDEM} ${S}/interrupted_run.lua out=${out}
  RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
message("${text}")
if(code EQUAL 0)
  message(FATAL_ERROR "expected the run to stop with an error, got exit code ${code}")
endif()
if(NOT text MATCHES "interrupted by SIG${SIGNAL} after step [0-9]+ of [0-9]+ .*holds [0-9]+ steps up to this one and loads")
  message(FATAL_ERROR "no interruption message")
endif()
execute_process(COMMAND ${OHMDEM} ${S}/load_state.lua file=${out} RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
message("${text}")
if(NOT code EQUAL 0 OR NOT text MATCHES "load_state: 63 elements")
  message(FATAL_ERROR "the interrupted run's file does not load")
endif()
execute_process(COMMAND ${H5LS} ${out}/steps RESULT_VARIABLE code OUTPUT_VARIABLE steps)
string(REGEX MATCHALL "Group" groups "${steps}")
list(LENGTH groups count)
if(count LESS 2)
  message(FATAL_ERROR "the file holds ${count} steps:\n${steps}")
endif()
message("interrupted by SIG${SIGNAL}: the file loads and holds ${count} steps")
