find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB OHMDEM_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(unit_tests ${OHMDEM_UNIT_TESTS})
target_link_libraries(unit_tests PRIVATE ohmdem_core Catch2::Catch2)
target_compile_definitions(unit_tests PRIVATE OHMDEM_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# Unit tests run two OpenMP threads: PROCESSORS 2 keeps ctest -j from
# oversubscribing the cores (spinning OpenMP barriers then crawl).
catch_discover_tests(unit_tests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2" PROCESSORS 2)

# Script-level tests: run the real executable on a script and check its exit
# code and what it prints (tests/run_script.cmake).
function(ohmdem_script_test name script expect_exit pattern)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DOHMDEM=$<TARGET_FILE:ohmdem> -DSCRIPT=${script}
            -DEXPECT_EXIT=${expect_exit} -DPATTERN=${pattern} -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}
            -DARGS=${ARGN} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_script.cmake)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2" PROCESSORS 2)
endfunction()

set(S ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
ohmdem_script_test(script_syntax_error   ${S}/syntax_error.lua   fail "syntax_error.lua:4:")
ohmdem_script_test(script_runtime_error  ${S}/runtime_error.lua  fail "runtime_error.lua:6: attempt to")
ohmdem_script_test(script_unknown_key    ${S}/unknown_key.lua    fail "unknown_key.lua:3: ohm.material: unknown key 'resistivty' \\(did you mean 'resistivity'\\?\\)")
ohmdem_script_test(script_wrong_type     ${S}/wrong_type.lua     fail "wrong_type.lua:4: ohm.cylinder: key 'radius' must be a number, got string")
ohmdem_script_test(script_negative_radius ${S}/negative_radius.lua fail "negative_radius.lua:3: ohm.sphere: key 'radius' must be positive")
ohmdem_script_test(script_bad_material   ${S}/bad_material.lua   fail "bad_material.lua:3: ohm.material: material 'x': density must be positive")
ohmdem_script_test(script_callback_error ${S}/callback_error.lua fail "callback_error.lua:9: domain:select: the function failed at element 0: .*callback_error.lua:7:")
ohmdem_script_test(script_missing_file   ${S}/does_not_exist.lua fail "cannot open .*does_not_exist.lua")
ohmdem_script_test(script_lua_api        ${S}/lua_api.lua        pass "lua_api: all checks passed")
ohmdem_script_test(script_bad_numbers    ${S}/bad_numbers.lua    pass "bad_numbers: [0-9]+ values in [0-9]+ parameters checked")
ohmdem_script_test(script_bad_outputs    ${S}/bad_outputs.lua    pass "bad_outputs: all checks passed" "dir=${CMAKE_CURRENT_BINARY_DIR}")
ohmdem_script_test(script_voronoi_api ${S}/voronoi_api.lua pass "voronoi_api: .*all checks passed" "dir=${CMAKE_CURRENT_BINARY_DIR}")
ohmdem_script_test(script_checkpoint_restart ${S}/checkpoint_restart.lua pass
  "checkpoint_restart: 2 steppings continued bit for bit; all checks passed" "dir=${CMAKE_CURRENT_BINARY_DIR}")
# Random calls into the whole Lua API for 10 s (seeded): no crash, every failure a Lua error.
ohmdem_script_test(script_fuzz_api       ${S}/fuzz_api.lua       pass "fuzz_api: [0-9]+ calls .* no crash" "seed=1,seconds=10,dir=${CMAKE_CURRENT_BINARY_DIR}")
ohmdem_script_test(script_arguments      ${S}/arguments.lua      pass "spacing=0.0002 number, name=bar string" "spacing=2e-4,name=bar")
ohmdem_script_test(default_case          ""                      pass "analytic resistance rho_e l / A = 1\\.1618[0-9]+e-03 ohm.*DEM resistance +R = 1\\.[0-9]+e-03 ohm")
ohmdem_script_test(case_cylinder_uniform_lattice ${CMAKE_SOURCE_DIR}/lua/cases/cylinder_uniform.lua pass
  "bonds per element:.* 6:[0-9]+.*solver ldlt.*DEM resistance" "domain=lattice,spacing=2e-4,solver=ldlt")
ohmdem_script_test(cli_version           "--version"             pass "ohmdem [0-9]+\\.[0-9]+\\.[0-9]+")
ohmdem_script_test(cli_help              "--help"                pass "usage: ohmdem")
ohmdem_script_test(cli_bad_option        "--frobnicate"          fail "unknown option '--frobnicate'")
ohmdem_script_test(case_pack_notched ${CMAKE_SOURCE_DIR}/lua/cases/pack_cylinder.lua pass
  "interior_packing_fraction +0\\.[56][0-9]*.*mean radius [0-9.]+ um" "count=500,notched=1")
ohmdem_script_test(script_pack_bad_key ${S}/pack_bad_key.lua fail "pack_bad_key.lua:4: ohm.pack: unknown key 'cout' \\(did you mean 'count'\\?\\)")
ohmdem_script_test(script_scene_api ${S}/scene_api.lua pass "scene_api: all checks passed")
ohmdem_script_test(script_spice_api ${S}/spice_api.lua pass "spice_api: all checks passed" "dir=${CMAKE_CURRENT_BINARY_DIR}")
# --spice-check: the default case's lattice variant, every solved scene checked by ngspice.
ohmdem_script_test(cli_spice_check "--spice-check" pass "scene 1: ngspice check passed: [0-9]+ nodes"
  "${CMAKE_SOURCE_DIR}/lua/cases/cylinder_uniform.lua,domain=lattice,spacing=2.5e-4")
ohmdem_script_test(cli_spice_check_nothing "--spice-check" fail "solved no scene" "${S}/arguments.lua")
ohmdem_script_test(script_thermal_api ${S}/thermal_api.lua pass "thermal_api: all checks passed" "dir=${CMAKE_CURRENT_BINARY_DIR}")
ohmdem_script_test(script_mechanics_api ${S}/mechanics_api.lua pass "mechanics_api: .*all checks passed" "dir=${CMAKE_CURRENT_BINARY_DIR}")
ohmdem_script_test(case_joule_adiabatic ${CMAKE_SOURCE_DIR}/lua/cases/joule_adiabatic.lua pass
  "mean temperature rise +ours [0-9.]+ K +continuum 13\\.87[0-9]+ K.*heat stored / \\(V I t\\) of the DEM network - 1 = -?[0-9.]+e-1[0-9]" "count=500")
ohmdem_script_test(case_joule_steady ${CMAKE_SOURCE_DIR}/lua/cases/joule_steady.lua pass
  "peak rise: ours 28\\.5[0-9]+ K, continuum 28\\.5388[0-9] K" "domain=lattice,spacing=1e-4")
ohmdem_script_test(case_notched_joule ${CMAKE_SOURCE_DIR}/lua/cases/notched_joule.lua pass
  "resistance +ours [0-9.]+e-03 ohm +FEM 1\\.765451e-03 ohm.*centre rise.*maximum rise.*z mm" "count=1000,profile=1")

# Distributed runs (issue 7): the same answers on 1, 2 and 3 ranks, one
# thread each (--oversubscribe: more ranks than this machine's 2 cores).
add_executable(test_ranks mpi/test_ranks.cpp)
target_link_libraries(test_ranks PRIVATE ohmdem_core)
set(OHMDEM_MPI_ENV "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
foreach(ranks 1 2 3)
  add_test(NAME mpi_ranks_${ranks}
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe $<TARGET_FILE:test_ranks>)
  set_tests_properties(mpi_ranks_${ranks} PROPERTIES ENVIRONMENT "${OHMDEM_MPI_ENV}" PROCESSORS 2
    PASS_REGULAR_EXPRESSION "mpi ranks=${ranks}: all checks passed" TIMEOUT 300)
endforeach()

# The whole program under mpirun: a scene solved, heated (explicit series,
# a checkpoint resumed, implicit steps, steady state) and saved on 2 and 3
# ranks, its models on the ranks' shares, writes the same HDF5 files and
# reads back the same values as on one rank (h5diff from Debian's hdf5-tools).
find_program(H5DIFF h5diff REQUIRED)
foreach(ranks 2 3)
  add_test(NAME mpi_files_${ranks}
    COMMAND ${CMAKE_COMMAND} -DOHMDEM=$<TARGET_FILE:ohmdem> -DMPIEXEC=${MPIEXEC_EXECUTABLE} -DH5DIFF=${H5DIFF}
            -DSCRIPT=${S}/mpi_scene.lua -DRANKS=${ranks} -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi/compare_ranks.cmake)
  set_tests_properties(mpi_files_${ranks} PROPERTIES ENVIRONMENT "${OHMDEM_MPI_ENV}" PROCESSORS 2
    PASS_REGULAR_EXPRESSION "files of 1 and ${ranks} ranks: identical" TIMEOUT 300)
endforeach()

# Faults: one rank failing ends the job with its message; ranks with
# different inputs are refused with a message (never a hang: TIMEOUT).
function(ohmdem_mpi_script_test name ranks script expect_exit pattern)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DOHMDEM=$<TARGET_FILE:ohmdem> -DSCRIPT=${script}
            "-DLAUNCHER=${MPIEXEC_EXECUTABLE},-np,${ranks},--oversubscribe"
            -DEXPECT_EXIT=${expect_exit} -DPATTERN=${pattern} -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}
            -DARGS=${ARGN} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_script.cmake)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${OHMDEM_MPI_ENV}" PROCESSORS 2 TIMEOUT 120)
endfunction()
ohmdem_mpi_script_test(mpi_one_rank_fails 3 ${S}/mpi_faults.lua fail "mpi_faults.lua:[0-9]+: rank 2 gives up here" "fault=one_rank")
ohmdem_mpi_script_test(mpi_inconsistent_inputs 2 ${S}/mpi_faults.lua fail "the ranks disagree on ohm.lattice's arguments" "fault=inputs")
ohmdem_mpi_script_test(mpi_inconsistent_heat 2 ${S}/mpi_faults.lua fail "the ranks disagree on ohm.lattice's arguments" "fault=heat")
ohmdem_mpi_script_test(mpi_inconsistent_sets 3 ${S}/mpi_faults.lua fail "the ranks disagree on domain:face's arguments" "fault=sets")
ohmdem_mpi_script_test(mpi_inconsistent_values 3 ${S}/mpi_faults.lua fail "the ranks disagree on the network" "fault=values")
ohmdem_mpi_script_test(mpi_inconsistent_flux 2 ${S}/mpi_faults.lua fail "the ranks disagree on the network" "fault=flux")
ohmdem_mpi_script_test(mpi_nested_collective 2 ${S}/mpi_faults.lua fail "a check that the ranks agree needs every rank, but rank 0 is doing work alone" "fault=nested")
ohmdem_mpi_script_test(mpi_two_ranks_run 2 ${S}/mpi_faults.lua pass "mpi_faults: no fault raised" "fault=none")
ohmdem_mpi_script_test(mpi_direct_solver_refused 2 ${S}/mpi_faults.lua fail "mpi_faults.lua:[0-9]+: ohm.scene: electric: solver 'lu' runs on one rank only" "fault=direct")

# SIGINT and SIGTERM during sim:run: the last complete step is written and
# the file loads (tests/interrupt.cmake).
find_program(H5LS h5ls REQUIRED)
foreach(signal INT TERM)
  add_test(NAME run_interrupted_${signal}
    COMMAND ${CMAKE_COMMAND} -DOHMDEM=$<TARGET_FILE:ohmdem> -DH5LS=${H5LS} -DSIGNAL=${signal} -DS=${S}
            -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/interrupt.cmake)
  set_tests_properties(run_interrupted_${signal} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1"
    PASS_REGULAR_EXPRESSION "interrupted by SIG${signal}: the file loads" TIMEOUT 60)
  # ... and a run with a checkpoint, stopped and resumed with ohm.restart,
  # ends in the same state as one never stopped (tests/checkpoint_resume.cmake).
  add_test(NAME run_resumed_${signal}
    COMMAND ${CMAKE_COMMAND} -DOHMDEM=$<TARGET_FILE:ohmdem> -DH5DIFF=${H5DIFF} -DSIGNAL=${signal} -DS=${S}
            -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_resume.cmake)
  set_tests_properties(run_resumed_${signal} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1"
    PASS_REGULAR_EXPRESSION "interrupted by SIG${signal} and resumed: the end state is identical" TIMEOUT 120)
endforeach()

# ASan and UBSan (issue 8, point 5): a second, sanitized build of ohmdem runs
# the Lua-level subset (tests/sanitizers.cmake); -DOHMDEM_SANITIZE=... builds
# the whole suite that way (README, "Sanitizers").
if(NOT OHMDEM_SANITIZE)
  add_test(NAME sanitizers
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DS=${S} -DFUZZ_SECONDS=10
            -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/sanitizers.cmake)
  set_tests_properties(sanitizers PROPERTIES PROCESSORS 2 TIMEOUT 1500
    PASS_REGULAR_EXPRESSION "sanitizers: ohmdem built with -fsanitize=address,undefined")
endif()
# Beam calibration (issue 9): a 500-element bonded cylinder calibrated to
# AISI 304L, then its tension test gives E and nu back.
ohmdem_script_test(case_calibrate_beams ${CMAKE_SOURCE_DIR}/lua/cases/calibrate_beams.lua pass
  "tension test with them: E = 210\\.00 GPa \\(target 210\\), nu = 0\\.3000" "count=500")
# The coupled showcase (issue 9): a 2000-element notched bar pulled apart
# with a current through it, until the circuit opens.
ohmdem_script_test(case_notched_tension ${CMAKE_SOURCE_DIR}/lua/cases/notched_tension.lua pass
  "circuit open from u = [0-9.e+-]+ m" "count=2000")
