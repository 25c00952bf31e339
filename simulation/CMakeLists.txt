# Scan simulator and poseable default template (ground truth for tests and benchmarks).
# Eigen-only core (no PCL headers beyond pcl_common types): skeleton, skinning, cameras, noise;
# Assimp (private) reads motion-capture clips.
autopose_add_library(simulation
  SOURCES
    src/skeleton.cpp
    src/depth_camera.cpp
    src/scan_simulation.cpp
    src/poseable_template.cpp
    src/pose_presets.cpp
    src/dataset_manifest.cpp
    src/motion_clip.cpp
    src/motion_retargeting.cpp
  PUBLIC_DEPS autopose_surface autopose_common
  PRIVATE_DEPS OpenMP::OpenMP_CXX assimp::assimp)
