#pragma once

#include <pcl/point_representation.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

#include <ostream>

namespace autopose {

/** \brief The squeezed GPS embedding of a point (paper §2.1): (phi_1 / sqrt(lambda_1), ...,
  * phi_3 / sqrt(lambda_3)), normalised as in doc/gps.md. NaN when the point is not embedded.
  * \ingroup features */
struct GPSSignature3
{
  float gps[3];  ///< GPS coordinates 1..3 (descriptor entries)
  /** Number of entries in gps (3): GPSEstimation's default and largest number of eigenpairs. */
  static constexpr int
  descriptorSize ()
  {
    return 3;
  }
};

/** \brief A GPS embedding with 16 eigenfunctions; unused trailing entries are NaN.
  * \ingroup features */
struct GPSSignature16
{
  float gps[16];  ///< GPS coordinates 1..16; entries past the number of eigenpairs computed are NaN
  /** Number of entries in gps (16): GPSEstimation's default and largest number of eigenpairs. */
  static constexpr int
  descriptorSize ()
  {
    return 16;
  }
};

std::ostream&
operator<< (std::ostream& os, const GPSSignature3& p);
std::ostream&
operator<< (std::ostream& os, const GPSSignature16& p);

} // namespace autopose

POINT_CLOUD_REGISTER_POINT_STRUCT (autopose::GPSSignature3, (float[3], gps, gps))
POINT_CLOUD_REGISTER_POINT_STRUCT (autopose::GPSSignature16, (float[16], gps, gps))

namespace pcl {
template <>
class DefaultPointRepresentation<autopose::GPSSignature3>
: public DefaultFeatureRepresentation<autopose::GPSSignature3>
{};
template <>
class DefaultPointRepresentation<autopose::GPSSignature16>
: public DefaultFeatureRepresentation<autopose::GPSSignature16>
{};
} // namespace pcl
