// The knees and elbows of a template at rest, and how a posed copy bends them (limb_hinges.h).
#include <autopose/registration/limb_hinges.h>

#include "mesh_adjacency.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <mutex>

namespace autopose {
namespace registration {

namespace {

/** Heights above the sole and lengths along the limbs, as fractions of the standing height H
  * (Winter, Biomechanics and Motor Control of Human Movement, segment lengths). */
constexpr double kKneeHeight = 0.285;
/** The elbow's geodesic distance from the fingertips: hand 0.108 H and forearm 0.146 H, straight. */
constexpr double kElbowFromTip = 0.254;
/** The chest: 0.62-0.74 H above the sole (below the armpits at ~0.75 H, above the waist at 0.60 H),
  * within 0.09 H of the midline (the chest's half width, inside the upper arms); the head: above
  * the chin, 0.87 H, with a margin. */
constexpr double kChestLow = 0.62, kChestHigh = 0.74, kChestHalfWidth = 0.09, kHeadLow = 0.89;
/** Bands along a limb, from the joint: the upper segment's band 0.085-0.165 H above it (the middle
  * of a 0.25 H thigh or of a 0.19 H upper arm, short of the next joint), the joint's +-0.02 H, the
  * lower segment's 0.085-0.165 H below it (the middle of the shank or of the 0.146 H forearm). */
constexpr double kBandNear = 0.085, kBandFar = 0.165, kJointHalf = 0.02;
constexpr double kLegHalfWidth = 0.25;  ///< a leg's vertices lie within this x H of the midline, on its side
constexpr double kHandExclusion = 0.2;  ///< leg bands skip vertices this near a hand tip (hands hanging beside the thighs)

Eigen::Vector3d
centroid (const Eigen::MatrixX3d& v, const std::vector<int>& band)
{
  Eigen::Vector3d c = Eigen::Vector3d::Zero ();
  for (const int i : band)
    c += v.row (i).transpose ();
  return c / static_cast<double> (band.size ());
}

/** The signed angle (radians) from u = k - p to w = a - k about axis, both projected onto the plane
  * normal to it: positive when w is u turned by a positive angle about axis. */
double
signedBend (const Eigen::Vector3d& p, const Eigen::Vector3d& k, const Eigen::Vector3d& a, const Eigen::Vector3d& axis)
{
  Eigen::Vector3d u = k - p, w = a - k;
  u -= u.dot (axis) * axis;
  w -= w.dot (axis) * axis;
  if (u.norm () == 0.0 || w.norm () == 0.0)
    return std::numeric_limits<double>::quiet_NaN ();
  return std::atan2 (u.cross (w).dot (axis), u.dot (w));
}

/** The body frame of an upright rest template: up from the feet to the head, forward along the toes
  * (each foot tip from the centroid of the sole near it), the sole's height and the standing height.
  * forward is zero when the feet do not point one way. */
struct RestFrame
{
  Eigen::Vector3d up, forward, left, midline;  ///< midline: the crown's point at the sole's height
  double sole = 0.0, height = 0.0;
};

RestFrame
restFrame (const Eigen::MatrixX3d& v, const std::array<Eigen::Vector3d, 5>& tips)
{
  RestFrame f;
  f.up = (tips[0] - 0.5 * (tips[3] + tips[4])).normalized ();
  const Eigen::VectorXd h = v * f.up;
  f.sole = h.minCoeff ();
  f.height = h.maxCoeff () - f.sole;
  f.forward.setZero ();
  for (int foot = 3; foot <= 4; ++foot)
  {
    // The sole within a foot's length (0.15 H) of the toe tip, 0.05 H high: its centroid is the
    // mid-foot, behind the toes.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero ();
    int n = 0;
    for (Eigen::Index i = 0; i < v.rows (); ++i)
      if (h[i] - f.sole < 0.05 * f.height && (v.row (i).transpose () - tips[static_cast<std::size_t> (foot)]).norm () < 0.15 * f.height)
      {
        sum += v.row (i).transpose ();
        ++n;
      }
    if (n > 0)
      f.forward += tips[static_cast<std::size_t> (foot)] - sum / n;
  }
  f.forward -= f.forward.dot (f.up) * f.up;
  // Toes at least 0.02 H ahead of the mid-foot on average, or no front is known.
  if (f.forward.norm () < 2.0 * 0.02 * f.height)
    f.forward.setZero ();
  else
    f.forward.normalize ();
  f.left = f.up.cross (f.forward);
  f.midline = tips[0] - (tips[0].dot (f.up) - f.sole) * f.up;
  return f;
}

/** Bands at signed distances t along a limb (t(v), radial(v) from the caller), joint at t = 0,
  * the upper segment at t > 0. */
template <typename Along, typename Inside>
void
fillBands (Eigen::Index n, double height, const Along& along, const Inside& inside, LimbHinge& hinge)
{
  for (Eigen::Index i = 0; i < n; ++i)
  {
    if (!inside (i))
      continue;
    const double t = along (i) / height;
    if (t >= kBandNear && t <= kBandFar)
      hinge.upper.push_back (static_cast<int> (i));
    else if (std::abs (t) <= kJointHalf)
      hinge.joint.push_back (static_cast<int> (i));
    else if (t <= -kBandNear && t >= -kBandFar)
      hinge.lower.push_back (static_cast<int> (i));
  }
}

void
finish (const Eigen::MatrixX3d& v, LimbHinge& hinge)
{
  hinge.valid = hinge.upper.size () >= 3 && !hinge.joint.empty () && !hinge.lower.empty () && hinge.flexion_axis.norm () > 0.5;
  if (!hinge.valid)
    return;
  hinge.rest_angle = signedBend (centroid (v, hinge.upper), centroid (v, hinge.joint), centroid (v, hinge.lower), hinge.flexion_axis);
  hinge.valid = std::isfinite (hinge.rest_angle);
}

/** The rotation of the best rigid fit of the vertices from rest to posed. */
Eigen::Matrix3d
rigidRotation (const std::vector<int>& vertices, const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& posed)
{
  Eigen::Matrix3Xd from (3, static_cast<Eigen::Index> (vertices.size ())), to (3, static_cast<Eigen::Index> (vertices.size ()));
  for (std::size_t j = 0; j < vertices.size (); ++j)
  {
    from.col (static_cast<Eigen::Index> (j)) = rest.row (vertices[j]).transpose ();
    to.col (static_cast<Eigen::Index> (j)) = posed.row (vertices[j]).transpose ();
  }
  return Eigen::umeyama (from, to, false).topLeftCorner<3, 3> ();
}

} // namespace

std::array<LimbHinge, 4>
findLimbHinges (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips, TwistParts& parts)
{
  parts = TwistParts ();
  std::array<LimbHinge, 4> hinges;
  hinges[0].name = "left_knee";
  hinges[1].name = "right_knee";
  hinges[2].name = "left_elbow";
  hinges[3].name = "right_elbow";
  const Eigen::MatrixX3d& v = rest.vertices;
  for (const auto& t : tips)
    if (!t.allFinite ())
      return hinges;
  if (v.rows () == 0)
    return hinges;
  const RestFrame f = restFrame (v, tips);
  if (f.forward.norm () == 0.0 || !(f.height > 0.0))
    return hinges;
  const double H = f.height;
  auto lateral = [&] (const Eigen::Vector3d& p) { return (p - f.midline).dot (f.left); };
  auto heightOf = [&] (Eigen::Index i) { return v.row (i).dot (f.up) - f.sole; };
  for (int k = 0; k < 2; ++k)
  {
    // Knee: the leg on its foot's side of the midline, away from the hands; flexion carries the
    // heel backwards, a positive turn about left.
    LimbHinge& hinge = hinges[static_cast<std::size_t> (k)];
    const double side = lateral (tips[static_cast<std::size_t> (3 + k)]) >= 0.0 ? 1.0 : -1.0;
    hinge.flexion_axis = f.left;
    fillBands (
        v.rows (), H, [&] (Eigen::Index i) { return heightOf (i) - kKneeHeight * H; },
        [&] (Eigen::Index i) {
          const Eigen::Vector3d p = v.row (i).transpose ();
          const double l = side * lateral (p);
          return l > 0.0 && l < kLegHalfWidth * H && (p - tips[1]).norm () > kHandExclusion * H &&
                 (p - tips[2]).norm () > kHandExclusion * H;
        },
        hinge);
    finish (v, hinge);
  }
  std::vector<int> start, adj;
  detail::meshVertexAdjacency (rest, start, adj);
  for (int k = 0; k < 2; ++k)
  {
    // Elbow: bands by the geodesic distance from the hand tip along the arm (an arm at rest may be
    // bent); flexion carries the hand forwards, a positive turn about the upper arm x forward.
    LimbHinge& hinge = hinges[static_cast<std::size_t> (2 + k)];
    const Eigen::Vector3d& tip = tips[static_cast<std::size_t> (1 + k)];
    Eigen::Index nearest = 0;
    (v.rowwise () - tip.transpose ()).rowwise ().squaredNorm ().minCoeff (&nearest);
    std::vector<double> geodesic;
    detail::meshGeodesicFrom (rest, start, adj, {static_cast<int> (nearest)}, (kElbowFromTip + kBandFar + 0.05) * H, geodesic,
                              [] (int, double) {});
    fillBands (
        v.rows (), H, [&] (Eigen::Index i) { return geodesic[static_cast<std::size_t> (i)] - kElbowFromTip * H; },
        [&] (Eigen::Index i) { return std::isfinite (geodesic[static_cast<std::size_t> (i)]); }, hinge);
    if (hinge.upper.empty () || hinge.joint.empty ())
      continue;
    const Eigen::Vector3d upper_arm = centroid (v, hinge.joint) - centroid (v, hinge.upper);
    hinge.flexion_axis = upper_arm.cross (f.forward);
    if (hinge.flexion_axis.norm () > 0.0)
      hinge.flexion_axis.normalize ();
    finish (v, hinge);
  }
  // Twist parts: the chest (a band of the trunk between the arms) and the head.
  for (Eigen::Index i = 0; i < v.rows (); ++i)
  {
    const double h = heightOf (i) / H, l = std::abs (lateral (v.row (i).transpose ())) / H;
    if (h >= kChestLow && h <= kChestHigh && l < kChestHalfWidth)
      parts.chest.push_back (static_cast<int> (i));
    if (h >= kHeadLow && l < kChestHalfWidth)
      parts.head.push_back (static_cast<int> (i));
  }
  parts.up = f.up;
  return hinges;
}

double
hingeFlexion (const LimbHinge& hinge, const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& posed)
{
  if (!hinge.valid || posed.rows () != rest.rows ())
    return std::numeric_limits<double>::quiet_NaN ();
  const Eigen::Vector3d axis = rigidRotation (hinge.upper, rest, posed) * hinge.flexion_axis;
  return signedBend (centroid (posed, hinge.upper), centroid (posed, hinge.joint), centroid (posed, hinge.lower), axis);
}

double
partTwist (const std::vector<int>& a, const std::vector<int>& b, const Eigen::Vector3d& up, const Eigen::MatrixX3d& rest,
           const Eigen::MatrixX3d& posed)
{
  if (a.size () < 3 || b.size () < 3 || posed.rows () != rest.rows ())
    return std::numeric_limits<double>::quiet_NaN ();
  const Eigen::Matrix3d relative = rigidRotation (a, rest, posed).transpose () * rigidRotation (b, rest, posed);
  const Eigen::Quaterniond q (relative);
  // Swing-twist: the twist about up of the relative rotation (its quaternion's part along up).
  const double twist = std::abs (2.0 * std::atan2 (q.vec ().dot (up), q.w ()));
  return twist > M_PI ? 2.0 * M_PI - twist : twist;
}

FrontBackStructure
findFrontBackStructure (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips)
{
  FrontBackStructure s;
  s.hinges = findLimbHinges (rest, tips, s.parts);
  return s;
}

std::shared_ptr<const FrontBackStructure>
frontBackStructureOf (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips)
{
  // Keyed by the content (FNV-1a over the 64-bit words of the vertex coordinates and the tips,
  // a word per step: the key costs a small share of the check): a template at another address,
  // or another template at the same one, is never confused.
  std::uint64_t key = 1469598103934665603ull;
  auto add = [&key] (double x) {
    std::uint64_t word = 0;
    std::memcpy (&word, &x, sizeof (double));
    key = (key ^ word) * 1099511628211ull;
  };
  for (Eigen::Index i = 0; i < rest.vertices.size (); ++i)
    add (rest.vertices.data ()[i]);
  for (const Eigen::Vector3d& t : tips)
    for (int c = 0; c < 3; ++c)
      add (t[c]);
  // A few templates at most in one process; the oldest entry goes first.
  constexpr std::size_t kCachedTemplates = 4;
  static std::mutex mutex;
  static std::deque<std::pair<std::uint64_t, std::shared_ptr<const FrontBackStructure>>> cache;
  {
    const std::lock_guard<std::mutex> lock (mutex);
    for (const auto& entry : cache)
      if (entry.first == key)
        return entry.second;
  }
  auto structure = std::make_shared<const FrontBackStructure> (findFrontBackStructure (rest, tips));
  const std::lock_guard<std::mutex> lock (mutex);
  for (const auto& entry : cache)
    if (entry.first == key)
      return entry.second;
  if (cache.size () == kCachedTemplates)
    cache.pop_front ();
  cache.emplace_back (key, structure);
  return structure;
}

FrontBackCheck
checkFrontBack (const TriangleMesh& rest, const std::array<Eigen::Vector3d, 5>& tips, const Eigen::MatrixX3d& posed)
{
  return checkFrontBack (findFrontBackStructure (rest, tips), rest.vertices, posed);
}

FrontBackCheck
checkFrontBack (const FrontBackStructure& structure, const Eigen::MatrixX3d& rest, const Eigen::MatrixX3d& posed)
{
  FrontBackCheck check;
  const std::array<LimbHinge, 4>& hinges = structure.hinges;
  const TwistParts& parts = structure.parts;
  const double degrees = 180.0 / M_PI;
  double worst = 1.0;  // how far beyond its limit the worst part is (> 1: reversed)
  auto consider = [&] (const std::string& part, double excess, const std::string& sentence) {
    if (excess > worst)
    {
      worst = excess;
      check.reversed_part = part;
      check.reason = sentence;
    }
  };
  char text[200];
  for (std::size_t k = 0; k < hinges.size (); ++k)
  {
    check.flexion_degrees[k] = degrees * hingeFlexion (hinges[k], rest, posed);
    if (!(check.flexion_degrees[k] < 0.0))
      continue;
    std::snprintf (text, sizeof (text), "the %s bends %.0f degrees against its joint (a person's: at most %.0f)",
                   hinges[k].name.c_str (), -check.flexion_degrees[k], kMaxHingeReversalDegrees);
    consider (hinges[k].name, -check.flexion_degrees[k] / kMaxHingeReversalDegrees, text);
  }
  check.head_twist_degrees = degrees * partTwist (parts.chest, parts.head, parts.up, rest, posed);
  std::snprintf (text, sizeof (text), "the head is turned %.0f degrees against the chest (a person's: at most %.0f)",
                 check.head_twist_degrees, kMaxPartTwistDegrees);
  if (std::isfinite (check.head_twist_degrees))
    consider ("head", check.head_twist_degrees / kMaxPartTwistDegrees, text);
  for (std::size_t k = 0; k < 2; ++k)
  {
    check.thigh_twist_degrees[k] = degrees * partTwist (parts.chest, hinges[k].upper, parts.up, rest, posed);
    std::snprintf (text, sizeof (text), "the %s thigh is turned %.0f degrees against the chest (a person's: at most %.0f)",
                   k == 0 ? "left" : "right", check.thigh_twist_degrees[k], kMaxPartTwistDegrees);
    if (std::isfinite (check.thigh_twist_degrees[k]))
      consider (k == 0 ? "left_thigh" : "right_thigh", check.thigh_twist_degrees[k] / kMaxPartTwistDegrees, text);
  }
  return check;
}

} // namespace registration
} // namespace autopose
