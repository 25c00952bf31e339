# Tests of autopose_features.
autopose_add_test(test_spectral_embedding SOURCES test_spectral_embedding.cpp DEPS autopose_features TIMEOUT 120)
autopose_add_test(test_gps_estimation SOURCES test_gps_estimation.cpp DEPS autopose_features pcl_io TIMEOUT 120)
autopose_add_test(test_gps_real_bodies SOURCES test_gps_real_bodies.cpp DEPS autopose_features autopose_simulation autopose_surface
  TIMEOUT 120)
if(TARGET autopose_gps)
  # Not autopose_add_test: the command is wrapped in xvfb-run -a when there is no display.
  add_executable(test_gps_tool test_gps_tool.cpp ${AUTOPOSE_SANITIZER_SOURCES})
  target_link_libraries(test_gps_tool PRIVATE autopose_features pcl_io VTK::IOImage autopose_test_support autopose_build_flags)
  target_compile_definitions(test_gps_tool PRIVATE AUTOPOSE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME test_gps_tool COMMAND sh -c
    "if [ -z \"$DISPLAY\" ]; then exec xvfb-run -a \"$0\" \"$1\"; else exec \"$0\" \"$1\"; fi"
    $<TARGET_FILE:test_gps_tool> $<TARGET_FILE:autopose_gps>)
  set_tests_properties(test_gps_tool PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE ${AUTOPOSE_SKIP_EXIT_CODE})
endif()
