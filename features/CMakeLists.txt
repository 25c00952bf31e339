# GPSEstimation: squeezed spectral embedding (paper §2.1).
autopose_add_library(features
  SOURCES
    src/spectral_embedding.cpp
  PUBLIC_DEPS autopose_common Eigen3::Eigen
  PRIVATE_DEPS pcl_kdtree FLANN::FLANN $<BUILD_INTERFACE:autopose_spectra> OpenMP::OpenMP_CXX)
