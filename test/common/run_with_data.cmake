# ctest wrapper of a command that reads the shared data folder (autopose_add_data_test in
# test/CMakeLists.txt): skips it as shared_data_check.cmake says, otherwise runs COMMAND (a ;-list)
# with its output passed through and fails on a non-zero exit.
include(${CMAKE_CURRENT_LIST_DIR}/shared_data_check.cmake)
if(AUTOPOSE_DATA_SKIP)
  return()
endif()
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "exit ${rc}: ${COMMAND}")
endif()
