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
  set_tests_properties(autopose_simulate_bad_pose PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(autopose_simulate_help autopose_simulate_run autopose_simulate_bad_pose PROPERTIES TIMEOUT 60)
endif()
if(TARGET autopose_make_dataset)
  add_test(NAME autopose_make_dataset_small COMMAND autopose_make_dataset ${CMAKE_CURRENT_BINARY_DIR}/dataset_smoke -points 500 -random 1)
  set_tests_properties(autopose_make_dataset_small PROPERTIES TIMEOUT 60)
endif()
