// Precompiled instantiation of NonRigidGradientFlowRegistration for the point types the tools use.
#include <autopose/registration/impl/non_rigid_gradient_flow_registration.hpp>

#include <pcl/point_types.h>

template class autopose::registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;
