# The shared-data skip convention for ctest script tests (shared_data.h has it for GoogleTest):
# included by run_tool.cmake and run_with_data.cmake with DATA_DIR (the folder) and DATA_FILES
# (files relative to it, separated by '|'). A missing folder prints the skip line below (the test's
# SKIP_REGULAR_EXPRESSION, AUTOPOSE_DATA_SKIP_REGEX in test/CMakeLists.txt) and sets
# AUTOPOSE_DATA_SKIP, unless AUTOPOSE_REQUIRE_DATA=1 (CI): then it is a failure. A folder without one
# of the files is always a failure (a wrong path or an incomplete copy).
# The environment variable AUTOPOSE_DATA_DIR overrides DATA_DIR at run time (shared_data_dir.h).
set(AUTOPOSE_DATA_SKIP FALSE)
if(NOT "$ENV{AUTOPOSE_DATA_DIR}" STREQUAL "")
  set(DATA_DIR "$ENV{AUTOPOSE_DATA_DIR}")
endif()
if(DEFINED DATA_DIR)
  if(NOT IS_DIRECTORY "${DATA_DIR}")
    if("$ENV{AUTOPOSE_REQUIRE_DATA}" STREQUAL "1")
      message(FATAL_ERROR "shared data folder ${DATA_DIR} is missing (AUTOPOSE_DATA_DIR) and AUTOPOSE_REQUIRE_DATA=1")
    endif()
    message("[autopose skip] shared data folder ${DATA_DIR} is missing (AUTOPOSE_DATA_DIR; research-only scans, "
            "see README.md): test skipped; AUTOPOSE_REQUIRE_DATA=1 makes this a failure")
    set(AUTOPOSE_DATA_SKIP TRUE)
  else()
    string(REPLACE "|" ";" _autopose_data_files "${DATA_FILES}")
    foreach(_file IN LISTS _autopose_data_files)
      if(NOT EXISTS "${DATA_DIR}/${_file}")
        message(FATAL_ERROR "shared data folder ${DATA_DIR} has no ${_file} (a wrong path or an incomplete copy)")
      endif()
    endforeach()
  endif()
endif()
