# Tests of the tools' shared batch helpers (tools/batch/) and the batch / scale-out recipes.
autopose_add_test(test_batch_helpers SOURCES test_batch_helpers.cpp DEPS autopose_tool_batch autopose_common TIMEOUT 60)
# autopose_pose_sequence (issue 24): the lost-tracking test and state; a 3-frame simulated motion,
# resumability, bad input.
autopose_add_test(test_pose_sequence_tracking SOURCES test_pose_sequence_tracking.cpp
  ${CMAKE_SOURCE_DIR}/tools/autopose_pose_sequence_tracking.cpp
  DEPS autopose_tool_batch autopose_registration autopose_surface autopose_common TIMEOUT 60)
if(TARGET autopose_pose_sequence AND TARGET autopose_simulate)
  add_test(NAME test_pose_sequence_tool COMMAND ${CMAKE_COMMAND} -DSIMULATE=$<TARGET_FILE:autopose_simulate>
    -DTOOL=$<TARGET_FILE:autopose_pose_sequence> -DBVH=/usr/share/assimp/models/BVH/01_01.bvh
    -DDIR=${CMAKE_BINARY_DIR}/pose_sequence_tool -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_sequence.cmake)
  set_tests_properties(test_pose_sequence_tool PROPERTIES TIMEOUT 600)
  add_test(NAME test_pose_sequence_bad_input COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:autopose_pose_sequence>
    -DDIR=${CMAKE_BINARY_DIR}/pose_sequence_bad_input -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pose_sequence_bad_input.cmake)
  set_tests_properties(test_pose_sequence_bad_input PROPERTIES TIMEOUT 60)
endif()
