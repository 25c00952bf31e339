# Surface sampling, control mesh, tetrahedral volume (TetGen), mean value coordinates, template bundle.
# TetGen (AGPL-3+) lives in its own target autopose_tetgen (surface/tetgen).
add_subdirectory(tetgen)
autopose_add_library(surface
  SOURCES
    src/mesh_sampling.cpp
    src/tetrahedral_mesh.cpp
    src/mean_value_coordinates.cpp
    src/quadric_decimation.cpp
    src/vtk_simplification.cpp
    src/mesh_refinement.cpp
    src/control_mesh.cpp
    src/template_bundle.cpp
    src/bundle_cache_file.cpp
    src/template_bundle_observer.cpp
  PUBLIC_DEPS autopose_common autopose_tetgen OpenMP::OpenMP_CXX
  PRIVATE_DEPS VTK::FiltersCore VTK::CommonDataModel VTK::CommonCore)
