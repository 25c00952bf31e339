# Robustness suite (issue 23): hostile inputs, options and output paths; generated inputs only.
autopose_add_test(test_robustness_readers SOURCES test_robustness_readers.cpp DEPS autopose_common pcl_io TIMEOUT 120)
if(TARGET autopose_gps AND TARGET autopose_pose)
  set(_robustness_tools autopose_gps autopose_correspond autopose_pose autopose_template autopose_control_mesh
      autopose_simulate autopose_make_dataset autopose_pose_sequence)
  # About 290 tool runs, most refused within 0.2 s CPU: the timeout leaves room for a loaded machine.
  autopose_add_test(test_robustness_tools SOURCES test_robustness_tools.cpp DEPS autopose_common pcl_io CUSTOM_MAIN
    ARGS $<TARGET_FILE_DIR:autopose_gps> TIMEOUT 900)
  add_dependencies(test_robustness_tools ${_robustness_tools})
  # Scans that are no one person: a blob, two people side by side, a subnormal scale (one posing).
  autopose_add_test(test_robustness_bodies SOURCES test_robustness_bodies.cpp DEPS autopose_common pcl_io CUSTOM_MAIN
    ARGS $<TARGET_FILE_DIR:autopose_gps> TIMEOUT 300)
  add_dependencies(test_robustness_bodies autopose_gps autopose_correspond autopose_pose autopose_simulate)
endif()
# Two people in contact (contact_pairs.h): a quick test from both people's truth, and the benchmark
# of doc/benchmark_robustness.md (run by hand).
autopose_add_test(test_robustness_contact SOURCES test_robustness_contact.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common TIMEOUT 300)
add_executable(autopose_benchmark_contact benchmark_contact.cpp ${AUTOPOSE_SANITIZER_SOURCES})
target_link_libraries(autopose_benchmark_contact PRIVATE autopose_registration autopose_simulation autopose_surface
  autopose_common autopose_build_flags)
# The fuzzer and tool-memory benchmark (run by hand, doc/benchmark_robustness.md), and a short
# bounded run of it in ctest: no crash, hang, foreign exception or silent garbage in 1 s per reader.
# The BVH reader's translation unit alone (Assimp and Eigen only), so that the fuzzer, and its
# sanitizer build, need no simulation library.
add_executable(autopose_benchmark_robustness benchmark_robustness.cpp ${CMAKE_SOURCE_DIR}/simulation/src/motion_clip.cpp
  ${AUTOPOSE_SANITIZER_SOURCES})
target_include_directories(autopose_benchmark_robustness PRIVATE ${CMAKE_SOURCE_DIR}/simulation/include)
target_link_libraries(autopose_benchmark_robustness PRIVATE autopose_common pcl_io assimp::assimp autopose_build_flags)
add_test(NAME fuzz_readers_bounded COMMAND autopose_benchmark_robustness -seconds 1
  -corpus ${CMAKE_BINARY_DIR}/test_scratch/fuzz_readers_bounded)
set_tests_properties(fuzz_readers_bounded PROPERTIES TIMEOUT 300)
if(AUTOPOSE_SANITIZE)
  # The readers' refusals of cut VTK files leave VTK's error-message buffer behind (see lsan.supp).
  set(_lsan "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/test/common/lsan.supp:print_suppressions=0")
  set_tests_properties(test_robustness_readers fuzz_readers_bounded PROPERTIES ENVIRONMENT "${_lsan}")
  if(TARGET test_robustness_tools)
    set_tests_properties(test_robustness_tools PROPERTIES ENVIRONMENT "${_lsan}")
  endif()
endif()
