# Thin command-line shells over the libraries (binaries autopose_*).
# What the batch and sequence tools share (tools/batch/: frame lists, -shard/-frames, skip-done,
# the JSON-lines report, the batch progress line); not installed.
add_library(autopose_tool_batch STATIC batch/frame_list.cpp batch/item_selection.cpp batch/batch_outputs.cpp
  batch/jsonl_report.cpp batch/batch_progress.cpp)
target_include_directories(autopose_tool_batch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(autopose_tool_batch PUBLIC autopose_common PRIVATE autopose_build_flags)
autopose_add_tool(template SOURCES autopose_template.cpp DEPS autopose_registration autopose_surface autopose_common pcl_common)
# -- correspondences --
autopose_add_tool(correspond SOURCES autopose_correspond.cpp
  DEPS autopose_registration autopose_features autopose_surface autopose_common pcl_visualization)
autopose_add_tool(benchmark_correspondence SOURCES autopose_benchmark_correspondence.cpp
  DEPS autopose_registration autopose_simulation autopose_features autopose_surface autopose_common)
target_compile_definitions(autopose_benchmark_correspondence PRIVATE
  AUTOPOSE_DATA_DIR="${AUTOPOSE_DATA_DIR}" AUTOPOSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# -- simulation --
autopose_add_tool(simulate SOURCES autopose_simulate.cpp DEPS autopose_simulation autopose_common pcl_visualization)
autopose_add_tool(make_dataset SOURCES autopose_make_dataset.cpp DEPS autopose_simulation autopose_common)
# -- surface --
autopose_add_tool(control_mesh SOURCES autopose_control_mesh.cpp
  DEPS autopose_registration autopose_surface autopose_common pcl_visualization VTK::IOLegacy VTK::CommonDataModel)
# -- features (GPS) --
autopose_add_tool(gps SOURCES autopose_gps.cpp DEPS autopose_features autopose_surface autopose_common pcl_io pcl_visualization)
autopose_add_tool(benchmark_surface SOURCES autopose_benchmark_surface.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common pcl_common)
target_compile_definitions(autopose_benchmark_surface PRIVATE
  AUTOPOSE_DATA_DIR="${AUTOPOSE_DATA_DIR}" AUTOPOSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
autopose_add_tool(benchmark_gps SOURCES autopose_benchmark_gps.cpp DEPS autopose_features autopose_surface autopose_common)
target_compile_definitions(autopose_benchmark_gps PRIVATE AUTOPOSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# -- posing --
autopose_add_tool(pose SOURCES autopose_pose.cpp pose_batch.cpp
  DEPS autopose_tool_batch autopose_registration autopose_features autopose_surface autopose_common pcl_filters pcl_visualization)
autopose_add_tool(benchmark_motion SOURCES autopose_benchmark_motion.cpp
  DEPS autopose_registration autopose_simulation autopose_features autopose_surface autopose_common)
target_compile_definitions(autopose_benchmark_motion PRIVATE AUTOPOSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
autopose_add_tool(benchmark_pose SOURCES autopose_benchmark_pose.cpp
  DEPS autopose_registration autopose_simulation autopose_features autopose_surface autopose_common pcl_filters pcl_visualization VTK::IOImage VTK::CommonDataModel VTK::RenderingFreeType)
target_compile_definitions(autopose_benchmark_pose PRIVATE
  AUTOPOSE_DATA_DIR="${AUTOPOSE_DATA_DIR}" AUTOPOSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
autopose_add_tool(benchmark_solver SOURCES autopose_benchmark_solver.cpp
  DEPS autopose_registration autopose_simulation autopose_features autopose_surface autopose_common)
target_compile_definitions(autopose_benchmark_solver PRIVATE AUTOPOSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
autopose_add_tool(benchmark_verification SOURCES autopose_benchmark_verification.cpp
  DEPS autopose_registration autopose_simulation autopose_features autopose_surface autopose_common)
autopose_add_tool(benchmark_motion_readings SOURCES autopose_benchmark_motion_readings.cpp
  DEPS autopose_registration autopose_simulation autopose_surface autopose_common)
autopose_add_tool(benchmark_limb_error SOURCES autopose_benchmark_limb_error.cpp
  DEPS autopose_registration autopose_simulation autopose_common)
# -- sequences (issue 24): tracking a captured motion --
autopose_add_tool(pose_sequence SOURCES autopose_pose_sequence.cpp autopose_pose_sequence_tracking.cpp autopose_pose_sequence_evidence.cpp
  DEPS autopose_tool_batch autopose_registration autopose_surface autopose_common)
autopose_add_tool(benchmark_sequence SOURCES autopose_benchmark_sequence.cpp autopose_pose_sequence_tracking.cpp autopose_pose_sequence_evidence.cpp
  DEPS autopose_tool_batch autopose_registration autopose_simulation autopose_surface autopose_common)
target_compile_definitions(autopose_benchmark_sequence PRIVATE AUTOPOSE_DATA_DIR="${AUTOPOSE_DATA_DIR}")
