#pragma once

#include <Eigen/Core>

#include <array>

namespace autopose {
namespace registration {

class ExtremaMatcher;

/** \brief Pose-invariant scale of a scan relative to the template (scan length per template
  * length) from the geodesic distances between their labelled extremities: the median, over the
  * extremity pairs labelled on both, of scan geodesic / template geodesic.
  *
  * Geodesic lengths along the body do not change with the pose, unlike the spread of the
  * correspondences that Umeyama's scale measures (and wrong pairs bias low). The median, not the
  * ratio of the sums, because one limb touching another (a hand on a thigh in the template's
  * A-pose, a bent knee) shortcuts the graph geodesics of every pair through that limb.
  * \param[in] template_geodesic extremity x extremity geodesic distances on the template
  *            (e.g. LabelledBody::geodesic of ExtremaMatcher::getTemplateBody)
  * \param[in] scan_geodesic the same on the scan (ExtremaMatcher::getScanBody)
  * \param[in] labelled per extremity: labelled on the scan (a partial labelling has one false)
  * \return the median ratio, or 0 when fewer than 3 pairs have positive finite lengths on both
  * \ingroup registration
  */
double
medianGeodesicScale (const Eigen::Matrix<double, 5, 5>& template_geodesic, const Eigen::Matrix<double, 5, 5>& scan_geodesic,
                     const std::array<bool, 5>& labelled);

/** \brief medianGeodesicScale of the last scan an ExtremaMatcher (or
  * ExtremaCorrespondenceEstimation::getMatcher) labelled; when fewer than 3 pairs are usable,
  * its LabelledExtremities::scale (ratio of the sums), 0 when that is not positive either. */
double
extremityScale (const ExtremaMatcher& matcher);

} // namespace registration
} // namespace autopose
