# A run stopped by SIGNAL and resumed from its checkpoint ends in the same
# state, bit for bit, as a run that was never stopped:
#   1. the run, uninterrupted: its end state (reference)
#   2. the same run, sent SIGNAL after a second (coreutils timeout): it must
#      stop with the interruption message naming the checkpoint
#   3. ohm.restart of that checkpoint, run on to the same end time
#   4. h5diff: the end states of 1 and 3 are identical
#   cmake -DOHMDEM=... -DH5DIFF=... -DSIGNAL=INT|TERM -DS=tests/scripts -DWORKDIR=... -P checkpoint_resume.cmake
set(base ${WORKDIR}/resume_${SIGNAL})
file(REMOVE ${base}_reference.h5 ${base}_reference_ck.h5 ${base}_resumed.h5 ${base}_ck.h5)
execute_process(COMMAND ${OHMDEM} ${S}/resumable_run.lua mode=run out=${base}_reference.h5
                        checkpoint=${base}_reference_ck.h5
  RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
message("${text}")
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the uninterrupted run failed")
endif()
execute_process(COMMAND timeout --preserve-status -s ${SIGNAL} 1 ${OHMDEM} ${S}/resumable_run.lua mode=run
                        out=${base}_resumed.h5 checkpoint=${base}_ck.h5
  RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
message("${text}")
if(code EQUAL 0 OR NOT text MATCHES "interrupted by SIG${SIGNAL} after step [0-9]+ of 18000 .*checkpoint .*_ck.h5 holds this step")
  message(FATAL_ERROR "expected the run to be interrupted and to name its checkpoint (exit code ${code})")
endif()
if(EXISTS ${base}_resumed.h5)
  message(FATAL_ERROR "the interrupted run wrote its end state")
endif()
execute_process(COMMAND ${OHMDEM} ${S}/resumable_run.lua mode=resume out=${base}_resumed.h5 checkpoint=${base}_ck.h5
  RESULT_VARIABLE code OUTPUT_VARIABLE text ERROR_VARIABLE text)
message("${text}")
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the resumed run failed")
endif()
execute_process(COMMAND ${H5DIFF} ${base}_reference.h5 ${base}_resumed.h5 RESULT_VARIABLE code OUTPUT_VARIABLE diff
  ERROR_VARIABLE diff)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the resumed run ends in another state:\n${diff}")
endif()
message("interrupted by SIG${SIGNAL} and resumed: the end state is identical")
