# ctest helper: runs COMMAND (a ;-list), checks its exit code against EXPECT_EXIT (0 or non-zero:
# "fail") and its output against EXPECT_REGEX.
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(EXPECT_EXIT STREQUAL "fail")
  if(rc EQUAL 0)
    message(FATAL_ERROR "expected a non-zero exit, got 0:\n${all}")
  endif()
elseif(NOT rc EQUAL 0)
  message(FATAL_ERROR "expected exit 0, got ${rc}:\n${all}")
endif()
if(DEFINED EXPECT_REGEX AND NOT all MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "output does not match '${EXPECT_REGEX}':\n${all}")
endif()
