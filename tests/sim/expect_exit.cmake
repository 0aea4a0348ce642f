# Runs `CMD simulate --out OUT --gap eye:3` and fails unless the exit code is EXPECT.
execute_process(COMMAND ${CMD} simulate --out ${OUT} --gap eye:3 RESULT_VARIABLE rc
                OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL EXPECT)
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT}: ${err}")
endif()
if(NOT err MATCHES "^axxb: error: ")
  message(FATAL_ERROR "stderr does not start with 'axxb: error: ': ${err}")
endif()
