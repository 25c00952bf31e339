// Explicit instantiations of GPSEstimation for the point types the tools use; other types:
// define AUTOPOSE_NO_PRECOMPILE before including gps_estimation.h.
#include <autopose/features/impl/gps_estimation.hpp>

#include <pcl/kdtree/impl/kdtree_flann.hpp>

template class autopose::GPSEstimation<pcl::PointXYZ, autopose::GPSSignature3>;
template class autopose::GPSEstimation<pcl::PointXYZ, autopose::GPSSignature16>;
// Nearest neighbours in signature space (correspondence search) need these (PCL #3868).
template class pcl::KdTreeFLANN<autopose::GPSSignature3>;
template class pcl::KdTreeFLANN<autopose::GPSSignature16>;
