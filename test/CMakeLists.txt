# One GoogleTest executable per class or module piece; data paths from AUTOPOSE_DATA_DIR.
if(NOT GTest_FOUND)
  message(FATAL_ERROR "GoogleTest not found: install libgtest-dev (scripts/install_deps.sh)")
endif()
add_subdirectory(common)
add_subdirectory(surface)
add_subdirectory(simulation)
add_subdirectory(features)
add_subdirectory(registration)
