# Surface sampling, control mesh, tetrahedral volume (TetGen), mean value coordinates, template bundle.
autopose_add_library(surface
  SOURCES
    src/mesh_sampling.cpp
  PUBLIC_DEPS autopose_common OpenMP::OpenMP_CXX)
