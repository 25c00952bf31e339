#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/extrema_matcher.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace autopose {
namespace registration {

double
medianGeodesicScale (const Eigen::Matrix<double, 5, 5>& template_geodesic, const Eigen::Matrix<double, 5, 5>& scan_geodesic,
                     const std::array<bool, 5>& labelled)
{
  std::vector<double> ratio;
  ratio.reserve (10);
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j)
    {
      const double t = template_geodesic (i, j), s = scan_geodesic (i, j);
      if (labelled[i] && labelled[j] && t > 0.0 && s > 0.0 && std::isfinite (t) && std::isfinite (s))
        ratio.push_back (s / t);
    }
  if (ratio.size () < 3)
    return 0.0;
  std::sort (ratio.begin (), ratio.end ());
  const std::size_t n = ratio.size ();
  return n % 2 == 1 ? ratio[n / 2] : 0.5 * (ratio[n / 2 - 1] + ratio[n / 2]);
}

double
extremityScale (const ExtremaMatcher& matcher)
{
  const LabelledExtremities& scan = matcher.getScanExtremities ();
  std::array<bool, 5> labelled;
  for (int e = 0; e < 5; ++e)
    labelled[e] = scan.index[e] >= 0 && matcher.getScanBody ().node[e] >= 0 && matcher.getTemplateBody ().node[e] >= 0;
  const double s = medianGeodesicScale (matcher.getTemplateBody ().geodesic, matcher.getScanBody ().geodesic, labelled);
  if (s > 0.0)
    return s;
  return scan.scale > 0.0 && std::isfinite (scan.scale) ? scan.scale : 0.0;
}

} // namespace registration
} // namespace autopose
