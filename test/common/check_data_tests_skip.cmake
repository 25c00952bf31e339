# ctest test test_data_tests_can_skip: every registered test whose command names the shared data
# folder (DATA_DIR) has a way to report a skip (SKIP_RETURN_CODE or SKIP_REGULAR_EXPRESSION), so
# that without the folder it is skipped, not failed or passed. GoogleTest executables read the
# folder at run time and are checked by CI's second run instead (.ci/run).
# -DCTEST=<ctest> -DBUILD_DIR=<build tree> -DDATA_DIR=<configured folder>
execute_process(COMMAND "${CTEST}" --show-only=json-v1 WORKING_DIRECTORY "${BUILD_DIR}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE json ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ctest --show-only=json-v1 failed (${rc}): ${err}")
endif()
file(REAL_PATH "${DATA_DIR}" data_real)
string(JSON count LENGTH "${json}" tests)
set(unskippable "")
set(checked 0)
math(EXPR last "${count} - 1")
foreach(i RANGE ${last})
  string(JSON name GET "${json}" tests ${i} name)
  string(JSON command ERROR_VARIABLE no_command GET "${json}" tests ${i} command)
  if(no_command OR name STREQUAL "test_data_tests_can_skip")
    continue()  # not built (nothing to run), or this test itself
  endif()
  if(NOT command MATCHES "${DATA_DIR}" AND NOT command MATCHES "${data_real}")
    continue()
  endif()
  math(EXPR checked "${checked} + 1")
  string(JSON properties GET "${json}" tests ${i} properties)
  if(NOT properties MATCHES "\"SKIP_(RETURN_CODE|REGULAR_EXPRESSION)\"")
    list(APPEND unskippable ${name})
  endif()
endforeach()
if(unskippable)
  message(FATAL_ERROR "these tests read ${DATA_DIR} but cannot report a skip without it (use autopose_add_data_test "
                      "or autopose_tool_data_test, test/CMakeLists.txt): ${unskippable}")
endif()
message("${checked} tests name ${DATA_DIR} in their command; every one can report a skip")
