# One GoogleTest executable per class or module piece; data paths from AUTOPOSE_DATA_DIR.
if(NOT GTest_FOUND)
  message(FATAL_ERROR "GoogleTest not found: install libgtest-dev (scripts/install_deps.sh)")
endif()
# The shared-data skip convention (test/common/shared_data.h): every test executable includes
# test/common and exits with 77 when it skipped a test, which ctest reports as skipped.
add_library(autopose_test_support INTERFACE)
target_include_directories(autopose_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(autopose_test_support INTERFACE GTest::gtest)
# AUTOPOSE_DATA_DIR in a test source: the configured folder, or the environment's (shared_data_dir.h).
target_compile_definitions(autopose_test_support INTERFACE AUTOPOSE_DATA_DIR_DEFAULT="${AUTOPOSE_DATA_DIR}")
target_compile_options(autopose_test_support INTERFACE "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/common/shared_data_dir.h")
add_library(autopose_gtest_main STATIC common/autopose_gtest_main.cpp)
target_link_libraries(autopose_gtest_main PUBLIC autopose_test_support PRIVATE autopose_build_flags)
set(AUTOPOSE_SKIP_EXIT_CODE 77)
# The line a skipped script test prints (test/common/shared_data_check.cmake).
set(AUTOPOSE_DATA_SKIP_REGEX "\\[autopose skip\\] shared data folder")

# autopose_add_data_test(<name> FILES <files relative to AUTOPOSE_DATA_DIR> COMMAND <command> [TIMEOUT s]):
# a ctest test of a command that reads the shared data, skipped when the folder is missing.
function(autopose_add_data_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "FILES;COMMAND" ${ARGN})
  list(JOIN ARG_FILES "|" _files)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DDATA_DIR=${AUTOPOSE_DATA_DIR} "-DDATA_FILES=${_files}"
    "-DCOMMAND=${ARG_COMMAND}" -P ${CMAKE_SOURCE_DIR}/test/common/run_with_data.cmake)
  set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "${AUTOPOSE_DATA_SKIP_REGEX}")
  if(ARG_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(surface)
add_subdirectory(simulation)
add_subdirectory(features)
add_subdirectory(registration)
add_subdirectory(robustness)
add_subdirectory(install)
if(TARGET autopose_tool_batch)
  add_subdirectory(tools)
endif()

# Every script test that names the shared data folder can report a skip (check_data_tests_skip.cmake).
add_test(NAME test_data_tests_can_skip COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND}
  -DBUILD_DIR=${CMAKE_BINARY_DIR} -DDATA_DIR=${AUTOPOSE_DATA_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/common/check_data_tests_skip.cmake)
set_tests_properties(test_data_tests_can_skip PROPERTIES TIMEOUT 60)
