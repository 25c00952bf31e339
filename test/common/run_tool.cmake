# ctest helper: runs COMMAND (a ;-list), checks its exit code against EXPECT_EXIT (0 or non-zero:
# "fail") and its output against EXPECT_REGEX. With DATA_DIR / DATA_FILES: skipped when the shared
# data folder is missing (shared_data_check.cmake).
include(${CMAKE_CURRENT_LIST_DIR}/shared_data_check.cmake)
if(AUTOPOSE_DATA_SKIP)
  return()
endif()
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
