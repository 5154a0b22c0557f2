# Runs ohmdem on SCRIPT (with ARGS, comma-separated key=value pairs) and checks
# that the exit code is zero (EXPECT_EXIT=pass) or non-zero (fail) and that
# stdout+stderr match the regular expression PATTERN. LAUNCHER (comma-
# separated, e.g. mpirun,-np,2) goes before ohmdem.
string(REPLACE "," ";" LAUNCHER "${LAUNCHER}")
set(command ${LAUNCHER} ${OHMDEM})
if(NOT "${SCRIPT}" STREQUAL "")
  list(APPEND command ${SCRIPT})
endif()
string(REPLACE "," ";" ARGS "${ARGS}")
if(NOT "${ARGS}" STREQUAL "")
  list(APPEND command ${ARGS})
endif()
execute_process(COMMAND ${command} WORKING_DIRECTORY ${WORKDIR}
  RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(EXPECT_EXIT STREQUAL "pass" AND NOT code EQUAL 0)
  message(FATAL_ERROR "expected exit code 0, got ${code}")
endif()
if(EXPECT_EXIT STREQUAL "fail" AND code EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit code, got 0")
endif()
if(NOT "${out}${err}" MATCHES "${PATTERN}")
  message(FATAL_ERROR "output does not match: ${PATTERN}")
endif()
