# Tests of autopose_registration.
# -- posing --
autopose_add_test(test_invertible_fem SOURCES test_invertible_fem.cpp DEPS autopose_registration TIMEOUT 60)
# -- correspondences --
autopose_add_test(test_extrema_correspondence SOURCES test_extrema_correspondence.cpp
  DEPS autopose_registration autopose_common TIMEOUT 120)
# -- posing --
autopose_add_test(test_gradient_flow SOURCES test_gradient_flow.cpp DEPS autopose_registration autopose_common TIMEOUT 120)
autopose_add_test(test_correspondence_tool SOURCES test_correspondence_tool.cpp TIMEOUT 300)
if(TARGET autopose_correspond)
  add_dependencies(test_correspondence_tool autopose_correspond)
endif()
# The doc/example program (VoxelGrid, StatisticalOutlierRemoval -> GPS -> extrema correspondences ->
# rejector -> gradient flow), built and run on ama_bouncing's partial cloud.
add_executable(pose_example ${CMAKE_SOURCE_DIR}/doc/example/pose_example.cpp)
target_link_libraries(pose_example PRIVATE autopose_registration autopose_features autopose_surface autopose_common pcl_filters autopose_build_flags)
add_test(NAME test_pose_example COMMAND pose_example ${AUTOPOSE_DATA_DIR}/ama_bouncing/source.obj
  ${AUTOPOSE_DATA_DIR}/ama_bouncing/target_pc.obj ${CMAKE_BINARY_DIR}/pose_example_posed.ply)
set_tests_properties(test_pose_example PROPERTIES TIMEOUT 120)
