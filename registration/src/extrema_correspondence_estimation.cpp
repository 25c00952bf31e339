#include <autopose/registration/impl/extrema_correspondence_estimation.hpp>

#include <pcl/point_types.h>

template class autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
