# GPSEstimation: squeezed spectral embedding (paper §2.1).
autopose_add_library(features
  SOURCES
    src/spectral_embedding.cpp
    src/gps_signature.cpp
    src/gps_estimation.cpp
  PUBLIC_DEPS autopose_common pcl_features pcl_kdtree pcl_search FLANN::FLANN Eigen3::Eigen
  PRIVATE_DEPS $<BUILD_INTERFACE:autopose_spectra> OpenMP::OpenMP_CXX)
