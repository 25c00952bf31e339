#pragma once

#include <Eigen/Core>

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace autopose {
namespace registration {

/** \brief The five labelled extremities of a human body (paper §2.2). Left and right are the
  * person's own. \ingroup registration */
enum class Extremity : int
{
  kHead = 0,
  kLeftHand = 1,
  kRightHand = 2,
  kLeftFoot = 3,
  kRightFoot = 4
};

/** Number of extremities (5). */
constexpr int kNumExtremities = 5;

/** \brief "head", "left_hand", "right_hand", "left_foot", "right_foot". */
const char*
extremityName (Extremity e);

/** \brief extremityName of index 0..4. */
inline const char*
extremityName (int e)
{
  return extremityName (static_cast<Extremity> (e));
}

/** \brief Parameters of the neighbour graph on which extremities and geodesic distances are
  * computed. Lengths are fractions of the shape's own size (scale-free). \ingroup registration */
struct BodyGraphParameters
{
  int target_nodes = 4000;             ///< the cloud is voxel-averaged to about this many nodes
  int k_neighbours = 8;                ///< fewer usable points than this give an empty graph
  double max_edge_factor = 4.0;        ///< edges longer than this x median edge are cut (outliers)
  double min_component_fraction = 0.01;///< smaller graph pieces are dropped as clutter
  double max_bridge_fraction = 0.15;   ///< pieces closer than this x bbox diagonal are bridged
  /** Cut contact edges (cutContactEdges: edges across the air between two surface sheets, e.g. a
    * forearm against the torso) after building the graph. */
  bool cut_contacts = false;
  /** An edge is a contact edge when the midpoint of its nodes' surface points is farther than this
    * x the voxel size from every input point. */
  double contact_gap = 0.4;
};

/** \brief Parameters of ExtremaCorrespondenceEstimation (doc/correspondence.md). Mismatches are
  * relative: sum |s G_T - G_S| / (s sum G_T) over the labelled pairs' geodesic distances.
  * \ingroup registration */
struct ExtremaParameters
{
  BodyGraphParameters graph;  ///< the neighbour graph of each body
  /** A peak of the geodesic distance from the body centre is a candidate extremity when its
    * persistence (peak minus the saddle where it joins a higher peak) is at least this fraction
    * of the largest geodesic distance from the centre. */
  double min_persistence = 0.06;
  /** Same for peaks of the norm of the squeezed embedding (used when embeddings are given and
    * fewer than five geodesic peaks reach min_labelled_strength). */
  double min_embedding_persistence = 0.08;
  int max_candidates = 12;             ///< strongest candidates kept for the labelling search
  /** An embedding peak within this fraction of the centre's eccentricity (geodesic) of an
    * existing candidate is the same extremity. */
  double merge_radius = 0.12;
  /** Labellings of five with a larger relative mismatch are refused: bodies fit at 0.01-0.06, a
    * room scene at 0.17. */
  double max_geodesic_error = 0.09;
  /** Candidates weaker than this (persistence / eccentricity) may not be labelled: extremities of
    * people measure 0.25 and more, clutter tips of a room scene below 0.1. */
  double min_labelled_strength = 0.12;
  /** Scan-to-template scale s is searched in [min_scale, max_scale] (both inputs in the same
    * length unit: s = 1 for a person of the template's size). */
  double min_scale = 0.6;   ///< smallest scan/template scale searched
  double max_scale = 1.67;  ///< largest scan/template scale searched
  /** When both embeddings are given, the paper's 4! embedding fit (best orthogonal map per limb
    * assignment) checks the chosen labelling: it is refused when an assignment that takes a hand
    * for a foot fits with a residual below this fraction of the best assignment that keeps the
    * labelling's hands and feet. 0 disables the check. */
  double embedding_check_ratio = 0.5;
  /** Left/right decisions of five with a confidence below this are refused, never guessed: on the
    * simulated benchmark right labellings have margins of 0.4 and more, wrong ones less. */
  double min_side_confidence = 0.4;
  /** A labelled extremity whose distances to the others fall short of the template's (scale fitted
    * on the other pairs) by more than this fraction of the head-foot length is a truncated limb's
    * stump, not the extremity; four without it may then be labelled. Right extremities fall short
    * by up to about 0.09. 0 disables. */
  double max_truncation = 0.10;
  /** When no five fit, accept four with exactly one extremity missing (a hand against the body, a
    * foot or the head out of view): the missing one is named in LabelledExtremities::missing and
    * never invented; stricter gates than for five (the three below). false = refuse. */
  bool allow_one_missing = true;
  /** Relative mismatch over the 6 pairs of four up to which they are accepted (stricter than five's
    * 0.09: wrong partial labellings of the benchmark reach 0.07). */
  double max_partial_geodesic_error = 0.06;
  /** Left/right confidence four need (one pair is decided from a single limb against the body's
    * midline, a weaker vote than a pair's). */
  double min_partial_side_confidence = 0.5;
  /** The best four must fit at least this much better (relative mismatch difference) than the best
    * of another structure (another extremity missing or other candidates): otherwise the scan does
    * not say which one is missing. */
  double min_partial_margin = 0.02;
  /** When no four fit and the scan has three or four strong candidates, accept the head and both
    * feet with both hands missing (hands against the body, e.g. crossed arms under noise); no
    * extended pair on the template's arms. Gates: max_two_missing_geodesic_error,
    * min_two_missing_margin, the head's tip area, every other strong candidate within a hand's
    * reach; a feet's side below min_partial_side_confidence leaves both feet variants to the
    * posing (getSideHypotheses). false = refuse. */
  bool allow_two_missing = true;
  /** Relative mismatch of a head-and-feet labelling up to which it is accepted: the two head-foot
    * distances in full, the feet's own distance only when longer than the template's or shorter
    * than 0.75 x it (contact at the crotch shortens it); as strict as four's. */
  double max_two_missing_geodesic_error = 0.06;
  /** The head-and-feet labelling must fit at least this much better than the best one with another
    * head or another pair of feet (as min_partial_margin). */
  double min_two_missing_margin = 0.02;
  /** When four with one hand missing are refused for the lone hand's side alone, label both hands
    * at it if two forearms meet there (hands joined; LabelledExtremities::hands_joined), under the
    * partial gates (fit without the hands' own distance, the feet's side). false = refuse. */
  bool allow_joined_hands = true;
  /** Refuse a scan labelling whose points fill a volume (surfaceGrowthExponent) or whose hands
    * and feet are no limbs' tips (measureLimbShape): a blob or a ball, not a body. */
  bool check_body_shape = true;
  int num_correspondences = 60;        ///< total correspondences including the five extremities
  Eigen::Vector3d template_up = Eigen::Vector3d::UnitY (); ///< rest-pose up axis of the template
  /** A body with fewer than four strong candidates is analysed once more on a graph of this many
    * times graph.target_nodes, kept when it has more strong candidates: a hand touching the body
    * closer than the voxel separates on the finer graph. 1 = off. */
  double refine_factor = 2.0;
  /** Threads for the candidates' distance fields and the descriptor matching (OpenMP). 1 = serial,
    * the default: on a shared 2-core machine threads made the stage slower whenever other
    * processes ran (every parallel region waits for a descheduled thread). The results do not
    * depend on it. */
  int threads = 1;
  /** When the labelling is not complete, the scan's graph is analysed once more with its contact
    * edges cut (BodyGraphParameters::cut_contacts, midpoint gap this x the voxel size: a forearm
    * beside the body, bridged by the voxel adjacency, shortens the geodesics through the contact);
    * taken only when it labels all five and passes every gate of five. Not for a body analysed on
    * the finer graph already. 0 = off. Only the scan's graph: cutting the template's too makes
    * one-camera scans wrong. */
  double contact_retry_gap = 0.4;
  /** After the contact retry, a labelling still not complete is retried on a graph of refine_factor
    * x the nodes. Off by default: it costs 2 x the time and labels nothing the contact retry does
    * not. */
  bool finer_retry = false;
};

/** \brief Five labelled extremities of one shape. Index -1 = not found. \ingroup registration */
struct LabelledExtremities
{
  std::array<int, kNumExtremities> index{{-1, -1, -1, -1, -1}}; ///< point index per Extremity
  std::array<Eigen::Vector3d, kNumExtremities> position;          ///< their positions
  double confidence = 0.0;           ///< 0..1, product of the labelling and left/right margins
  double side_confidence = 0.0;      ///< 0..1, left/right margin alone
  /** Five labelled: how much worse (same units as side_confidence, before its clamp to 1) each
    * left/right variant of the chosen labelling scored, indexed by swap mask relative to it
    * (bit 0: hands swapped, bit 1: feet swapped; [0] = 0). Infinite when not computed. */
  std::array<double, 4> side_gap{{0.0, std::numeric_limits<double>::infinity (), std::numeric_limits<double>::infinity (),
                                  std::numeric_limits<double>::infinity ()}};
  /** Five extremities labelled (or four with one missing) and only left/right left undecided
    * (side_confidence below ExtremaParameters::min_side_confidence, or min_partial_side_confidence):
    * refused, but the labelling and its side variants are there for a caller that can test them
    * (e.g. by posing, ExtremaMatcher::matchSideVariant). Also the head and both feet
    * (ExtremaParameters::allow_two_missing) whose feet's side is below min_partial_side_confidence:
    * only the feet's variants (swap mask 2) have a finite side_gap then. */
  bool side_undecided = false;
  double geodesic_error = 0.0;       ///< relative geodesic mismatch of the chosen labelling
  double scale = 1.0;                ///< scan length per template length
  /** Per extremity: signed relative mismatch of its four geodesic distances to the others,
    * sum (G_S - s G_T) / sum (s G_T); negative = the extremity sits short of the template's (a
    * truncated tip, e.g. a head without its crown on a single view). */
  std::array<double, kNumExtremities> extremity_error{{0.0, 0.0, 0.0, 0.0, 0.0}};
  /** Per extremity: surface around the tip relative to the template's (about 1 when the tip is
    * seen all round, about 0.5 when seen from one side only). */
  std::array<double, kNumExtremities> extremity_coverage{{0.0, 0.0, 0.0, 0.0, 0.0}};
  /** Per extremity: how far its geodesic distances to the other labelled ones fall short of the
    * template's (scale fitted on the pairs without it), as a fraction of the head-foot length;
    * above ExtremaParameters::max_truncation it is taken for a truncated limb. NaN = not labelled. */
  std::array<double, kNumExtremities> shortfall{{0.0, 0.0, 0.0, 0.0, 0.0}};
  /** Paper §2.2 embedding fit of the labelling (both embeddings given; NaN otherwise): best
    * residual of the 4 limb assignments keeping its hands and feet, and of the other 20. */
  double embedding_error = std::numeric_limits<double>::quiet_NaN ();
  double embedding_other_error = std::numeric_limits<double>::quiet_NaN ();  ///< see embedding_error
  bool complete = false;             ///< all five found and accepted
  /** Both hands labelled at one scan point: the hands are joined (two forearms meet at one tip,
    * e.g. hands clasped above the head); left_hand and right_hand have the same index. */
  bool hands_joined = false;
  /** Correspondences are returned: complete, or a partial labelling with exactly one extremity
    * missing (ExtremaParameters::allow_one_missing; its index is -1 and it is in missing), or the
    * head and feet with both hands missing (ExtremaParameters::allow_two_missing). */
  bool accepted = false;
  std::vector<Extremity> missing;    ///< extremities that could not be found (exactly those)
  /** Why the labelling was refused, or which extremity a partial labelling lacks and why
    * (empty if complete). */
  std::string message;
};

} // namespace registration
} // namespace autopose
