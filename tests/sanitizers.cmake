# The CI's sanitizer step (issue 8, point 5): builds a second copy of ohmdem
# with AddressSanitizer and UndefinedBehaviorSanitizer (-O0, the hot loops at
# -O1; the full sanitized test suite would take most of the CI budget) and
# runs the Lua-level subset through it. The copy is a unity build (the
# sources compiled in batches, each header parsed once per batch): 2.8
# against 4.3 min on 2 cores. Names in anonymous namespaces must then differ
# between sources; a clash fails here as a redefinition. Every sanitizer report is fatal
# (-fno-sanitize-recover=all), so a report fails the script's exit code; the
# output is also searched for one, in case a report comes from a child.
#
#   SOURCE_DIR  the ohmdem checkout    WORKDIR  where to build and run
#   S           tests/scripts          FUZZ_SECONDS  how long to fuzz
cmake_policy(SET CMP0007 NEW)  # keep the empty argument field of a run
set(build ${WORKDIR}/sanitized)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${build} -DCMAKE_BUILD_TYPE=None
                        -DCMAKE_CXX_FLAGS=-O0 -DOHMDEM_HOT_SOURCE_FLAGS=-O1
                        -DOHMDEM_SANITIZE=address,undefined -DOHMDEM_TESTS=OFF -DCMAKE_UNITY_BUILD=ON
                RESULT_VARIABLE code OUTPUT_QUIET)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "configuring the sanitized build failed (${code})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} --target ohmdem -j 2
                RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the sanitized build failed (${code}):\n${out}${err}")
endif()

# Open MPI's own start-up allocations read as leaks: leak checking is off.
set(ENV{ASAN_OPTIONS} "detect_leaks=0:abort_on_error=0")
set(ENV{UBSAN_OPTIONS} "print_stacktrace=1")
set(ENV{OMP_NUM_THREADS} 2)

# script, the line it prints when it passes, its arguments (comma-separated)
set(runs
  "lua_api.lua|lua_api: all checks passed|"
  "scene_api.lua|scene_api: all checks passed|"
  "bad_numbers.lua|bad_numbers: [0-9]+ values|"
  "bad_outputs.lua|bad_outputs: all checks passed|dir=${WORKDIR}"
  "thermal_api.lua|thermal_api: all checks passed|dir=${WORKDIR}"
  "mechanics_api.lua|mechanics_api: .*all checks passed|dir=${WORKDIR}"
  "spice_api.lua|spice_api: all checks passed|dir=${WORKDIR}"
  "checkpoint_restart.lua|checkpoint_restart: .*all checks passed|dir=${WORKDIR}"
  "voronoi_api.lua|voronoi_api: .*all checks passed|dir=${WORKDIR}"
  "fuzz_api.lua|fuzz_api: [0-9]+ calls .* no crash|seed=3,seconds=${FUZZ_SECONDS},dir=${WORKDIR}")
foreach(run IN LISTS runs)
  string(REPLACE "|" ";" fields "${run}")
  list(GET fields 0 script)
  list(GET fields 1 pattern)
  list(GET fields 2 arguments)
  string(REPLACE "," ";" arguments "${arguments}")
  string(TIMESTAMP start "%s")
  execute_process(COMMAND ${build}/ohmdem ${S}/${script} ${arguments} WORKING_DIRECTORY ${WORKDIR}
                  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(TIMESTAMP end "%s")
  math(EXPR seconds "${end} - ${start}")
  if(NOT code EQUAL 0 OR "${out}${err}" MATCHES "(AddressSanitizer|runtime error:|LeakSanitizer)"
     OR NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "under ASan/UBSan, ${script} failed (exit ${code}):\n${out}${err}")
  endif()
  message("sanitized ${script}: clean (${seconds} s)")
endforeach()
message("sanitizers: ohmdem built with -fsanitize=address,undefined; the Lua API, thermal, SPICE, "
        "checkpoint, Laguerre and fuzz scripts ran clean")
