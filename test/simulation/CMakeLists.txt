# Tests of autopose_simulation.
autopose_add_test(test_scan_simulation SOURCES test_scan_simulation.cpp DEPS autopose_simulation TIMEOUT 60)
autopose_add_test(test_poseable_template SOURCES test_poseable_template.cpp DEPS autopose_simulation TIMEOUT 60)
autopose_add_test(test_motion_retargeting SOURCES test_motion_retargeting.cpp DEPS autopose_simulation TIMEOUT 60)
autopose_add_test(test_hard_presets SOURCES test_hard_presets.cpp DEPS autopose_simulation TIMEOUT 120)
# Smoke runs of the simulation tools (exit codes; the library behaviour is tested above).
if(TARGET autopose_simulate)
  add_test(NAME autopose_simulate_help COMMAND autopose_simulate -h)
  add_test(NAME autopose_simulate_run COMMAND autopose_simulate ${CMAKE_CURRENT_BINARY_DIR}/smoke_scan.pcd
           -pose walking -shape another -cameras three -sigma 5 -outliers 0.01 -motion random)
  add_test(NAME autopose_simulate_bad_pose COMMAND autopose_simulate ${CMAKE_CURRENT_BINARY_DIR}/bad.pcd -pose moonwalk)
  add_test(NAME autopose_simulate_bvh COMMAND autopose_simulate ${CMAKE_CURRENT_BINARY_DIR}/smoke_bvh.pcd
           -bvh /usr/share/assimp/models/BVH/01_01.bvh -frame 1000 -cameras complete -points 2000)
  add_test(NAME autopose_simulate_bvh_bad_frame COMMAND autopose_simulate ${CMAKE_CURRENT_BINARY_DIR}/bad.pcd
           -bvh /usr/share/assimp/models/BVH/01_01.bvh -frame 2752)
  set_tests_properties(autopose_simulate_bad_pose autopose_simulate_bvh_bad_frame PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(autopose_simulate_help autopose_simulate_run autopose_simulate_bad_pose autopose_simulate_bvh
                       autopose_simulate_bvh_bad_frame PROPERTIES TIMEOUT 60)
endif()
if(TARGET autopose_make_dataset)
  add_test(NAME autopose_make_dataset_small COMMAND autopose_make_dataset ${CMAKE_CURRENT_BINARY_DIR}/dataset_smoke -points 500 -random 1)
  set(_dataset_timeout 60)
  if(AUTOPOSE_SANITIZE)
    set(_dataset_timeout 300)  # ASan + UBSan slow it ~14x, as autopose_add_test's timeouts say
  endif()
  set_tests_properties(autopose_make_dataset_small PROPERTIES TIMEOUT ${_dataset_timeout})
endif()
if(TARGET autopose_benchmark_motion)
  add_test(NAME autopose_benchmark_motion_help COMMAND autopose_benchmark_motion -h)
  add_test(NAME autopose_benchmark_motion_bad_condition COMMAND autopose_benchmark_motion -conditions complete,sideways
           -o ${CMAKE_CURRENT_BINARY_DIR}/motion.md)
  set_tests_properties(autopose_benchmark_motion_bad_condition PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(autopose_benchmark_motion_help autopose_benchmark_motion_bad_condition PROPERTIES TIMEOUT 60)
endif()
