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

/** \brief Parameters of ExtremaCorrespondenceEstimation. \ingroup registration */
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
  /** Labellings whose relative geodesic mismatch (sum |G_T - s G_S| / sum G_T over the ten
    * extremity pairs) exceeds this are refused. */
  double max_geodesic_error = 0.09;
  /** Candidates weaker than this (persistence / eccentricity) may not be labelled: real
    * extremities measured >= 0.25 on AMA scans, clutter tips of a room scene < 0.1. */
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
  /** Left/right decisions with a confidence below this are refused (never guess a side): over
    * the 243 simulated benchmark cases no right labelling had a margin below 0.4, while the three
    * wrongly accepted ones at 0.1 had 0.20-0.37 (doc/correspondence.md). */
  double min_side_confidence = 0.4;
  /** A labelled extremity whose distances to the others fall short of the template's (scale
    * fitted on the other pairs) by more than this fraction of the head-foot length is a truncated
    * limb's stump (a hand or foot cut off by the view), not the extremity: the five are then not
    * accepted, and four without it may be (allow_one_missing). Right extremities of the benchmark
    * measured shortfalls up to 0.092 with five labelled and 0.097 with four (two at sigma 20 mm over
    * it: 0.112, 0.148); stumps labelled in the hidden-extremity sets -0.013-0.158, median 0.096
    * (doc/correspondence.md). 0 disables. */
  double max_truncation = 0.10;
  /** When no five-labelling fits, accept a labelling of four with exactly one extremity missing
    * (a hand hidden against the body, a foot or the head out of view): the four are labelled and
    * extended, the missing one is named in LabelledExtremities::missing and never invented.
    * Stricter evidence than for five is required (max_partial_geodesic_error,
    * min_partial_side_confidence, min_partial_margin). false = refuse as before. */
  bool allow_one_missing = true;
  /** A four-labelling is accepted only below this relative geodesic mismatch over its 6 pairs.
    * Measured on the 243 simulated benchmark cases with the gates open (doc/correspondence.md):
    * right partial labellings 0.020-0.056, wrong ones 0.020-0.070. */
  double max_partial_geodesic_error = 0.06;
  /** Left/right confidence a partial labelling needs (one pair is decided from a single limb
    * against the body's midline): right ones measured 0.44-1.0, wrong ones 0.07-0.75 (the 0.75 one
    * is caught by min_partial_margin); 0.5 keeps a margin above the wrong left/right 0.34. */
  double min_partial_side_confidence = 0.5;
  /** The best four-labelling must fit at least this much better (relative mismatch difference)
    * than the best one of another structure (another extremity missing or other candidates):
    * right ones measured 0.027-0.148, wrong ones 0.0066-0.011 (and one at sigma 20 mm, 0.068, whose
    * error is the noise's). */
  double min_partial_margin = 0.02;
  /** When no four can be labelled and the scan has three or four strong candidates, accept the head
    * and both feet with both hands missing (hands against the body, e.g. crossed arms under noise):
    * the three are labelled and extended (no extended pair on the template's arms), both hands are
    * named in LabelledExtremities::missing. Gates (doc/correspondence.md step 16): the two head-foot
    * distances fit at most max_two_missing_geodesic_error (the feet's own distance only bounded: it
    * is contact-shortened at the crotch), min_two_missing_margin better than another head or pair of
    * feet, the head with a head's tip area, every other strong candidate within a hand's reach (step
    * 17); a feet's side confidence below min_partial_side_confidence leaves it side_undecided, and both
    * feet variants are offered for posing (getSideHypotheses). Measured (-hidden -two_missing, 9a12398):
    * six right labellings, no new wrong one, the Kinect frame refused; posed (pose benchmark): the crossed
    * arms at sigma 20 mm 18.6 mm vertex mean and color_mesh_0040 2.7 mm scan->mesh, both refused when off.
    * On by default since step 17 (doc/correspondence.md); false = refuse three as before. */
  bool allow_two_missing = true;
  /** Relative mismatch of a head-and-feet labelling (allow_two_missing) up to which it is accepted:
    * the two head-foot distances in full, the feet's distance only when longer than the template's
    * or shorter than 0.75 x it, over the template's three (as the four-labelling's gate; right ones
    * measured 0.0001-0.013, doc/correspondence.md step 16). */
  double max_two_missing_geodesic_error = 0.06;
  /** The head-and-feet labelling must fit at least this much better than the best one with another
    * head or another pair of feet (as min_partial_margin; right ones measured 0.021-0.17). */
  double min_two_missing_margin = 0.02;
  int num_correspondences = 60;        ///< total correspondences including the five extremities
  Eigen::Vector3d template_up = Eigen::Vector3d::UnitY (); ///< rest-pose up axis of the template
  /** A body with fewer than four candidates of min_labelled_strength (nothing can be labelled) is
    * analysed once more on a graph of this many times graph.target_nodes, kept when it has more
    * strong candidates (a hand touching the body, closer than the voxel, separates on the finer
    * graph: crossed arms at sigma 10 mm). 1 = off. Measured (doc/correspondence.md step 13): 2 turns
    * the refused sigma 10 mm crossed arms into a right partial labelling and changes nothing else
    * in the benchmark. */
  double refine_factor = 2.0;
  /** Threads for the candidates' distance fields and the descriptor matching (OpenMP). 1 = serial,
    * the default: on the shared 2-core machine two threads made the stage 4x slower whenever other
    * processes ran (every parallel region waits for a descheduled thread), while serial stays
    * within 50 ms (doc/correspondence.md step 14). The results do not depend on it. */
  int threads = 1;
  /** When the labelling on the normal graph is not complete, the scan's graph is copied and
    * analysed once more with its contact edges cut (BodyGraphParameters::cut_contacts, midpoint gap
    * this x the voxel size: a forearm or hand beside the body, bridged by the voxel adjacency,
    * shortens the geodesic distances through the contact), and that labelling is taken only when it
    * labels all five and passes every gate of a five-labelling. Not for a body already analysed on
    * the finer graph (refine_factor). 0 = off. Cutting every graph (the template's too) made one-camera scans wrong
    * (doc/correspondence.md step 15). */
  double contact_retry_gap = 0.4;
  /** After the contact retry, a labelling still not complete is retried on a graph of refine_factor
    * x the nodes (doc/correspondence.md step 13b; the analysis's own refinement of step 13 is
    * refine_factor alone). Off by default: since the contact retry (step 15) the benchmark's every
    * labelled point and pair is the same without it, and the scans that took it paid 2 x the time. */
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
