# Mesh and cloud types, I/O, validation, units: used by every module and tool.
autopose_add_library(common
  SOURCES
    src/triangle_mesh.cpp
    src/file_checks.cpp
    src/mesh_io.cpp
    src/cloud_io.cpp
    src/mesh_validation.cpp
    src/units.cpp
    src/default_template.cpp
    src/cloud_downsampling.cpp
    src/text_io.cpp
    src/command_line.cpp
    src/tool_main.cpp
    src/output_files.cpp
    src/coordinate_checks.cpp
    src/body_components.cpp
    src/progress.cpp
  PUBLIC_DEPS pcl_common Eigen3::Eigen
  PRIVATE_DEPS pcl_io pcl_filters pcl_search pcl_kdtree assimp::assimp VTK::IOLegacy VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore)
