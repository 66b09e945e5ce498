# Runs a command and checks its exit code and output:
#   cmake -DCMD="prog|arg1|arg2" -DEXPECT_EXIT=2 [-DEXPECT_REGEX=...] -P expect_exit.cmake
# ("|" separates the arguments). Fails with the command's output when either check fails.
string(REPLACE "|" ";" cmd "${CMD}")
execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT "${rc}" STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_EXIT}\n${out}${err}")
endif()
if(DEFINED EXPECT_REGEX AND NOT "${out}${err}" MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "output does not match \"${EXPECT_REGEX}\":\n${out}${err}")
endif()
message("${out}${err}")
