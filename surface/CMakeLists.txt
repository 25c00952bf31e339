# Surface sampling, control mesh, tetrahedral volume (TetGen), mean value coordinates, template bundle.
# TetGen (AGPL-3+) lives in its own target autopose_tetgen (surface/tetgen).
add_subdirectory(tetgen)
autopose_add_library(surface
  SOURCES
    src/mesh_sampling.cpp
    src/tetrahedral_mesh.cpp
    src/mean_value_coordinates.cpp
    src/quadric_decimation.cpp
    src/control_mesh.cpp
    src/template_bundle.cpp
    src/template_bundle_observer.cpp
  PUBLIC_DEPS autopose_common autopose_tetgen OpenMP::OpenMP_CXX)
