#pragma once

#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/extremity_roll.h>
#include <autopose/registration/extremity_scale.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/missing_limb.h>
#include <autopose/common/exceptions.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>

namespace autopose {
namespace registration {

template <typename PointSource, typename PointTarget, typename Scalar> bool
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::computePose ()
{
  error_.clear ();
  converged_ = false;
  fitness_ = std::numeric_limits<double>::quiet_NaN ();
  used_correspondences_.clear ();
  hypothesis_fits_.clear ();
  chosen_hypothesis_ = -1;
  if (!bundle_ || bundle_->volume.numTetrahedra () == 0 || bundle_->template_mesh.empty ())
  {
    error_ = "no template bundle (setTemplateBundle with a built control volume)";
    return (false);
  }
  const TemplateBundle& bundle = *bundle_;
  if (!target_ || target_->empty ())
  {
    error_ = "the target (scan) is empty or not set (setInputTarget)";
    return (false);
  }
  // Source: template points the correspondences index; the template vertices by default.
  PointCloudSourceConstPtr source = source_;
  if (!source)
  {
    PointCloudSourcePtr vertices (new PointCloudSource);
    vertices->resize (bundle.template_mesh.numVertices ());
    for (Eigen::Index i = 0; i < bundle.template_mesh.numVertices (); ++i)
    {
      (*vertices)[i].x = static_cast<float> (bundle.template_mesh.vertices (i, 0));
      (*vertices)[i].y = static_cast<float> (bundle.template_mesh.vertices (i, 1));
      (*vertices)[i].z = static_cast<float> (bundle.template_mesh.vertices (i, 2));
    }
    source = vertices;
  }
  Eigen::MatrixX3d scan (target_->size (), 3);
  for (std::size_t i = 0; i < target_->size (); ++i)
    scan.row (i) << (*target_)[i].x, (*target_)[i].y, (*target_)[i].z;
  if (!scan.allFinite ())
  {
    error_ = "the target has NaN or infinite points (remove them first, e.g. pcl::removeNaNFromPointCloud)";
    return (false);
  }

  // Correspondence sets to pose: the given hypotheses, the given set, or the estimator's (with its
  // left/right variants when the labelling's side is undecided).
  std::vector<pcl::Correspondences> sets;
  std::vector<int> masks;
  GradientFlowParameters parameters = parameters_;
  if (!hypotheses_.empty ())
  {
    for (std::size_t h = 0; h < hypotheses_.size (); ++h)
    {
      sets.push_back (hypotheses_[h] ? *hypotheses_[h] : pcl::Correspondences ());
      masks.push_back (h < hypothesis_masks_.size () ? hypothesis_masks_[h] : -1);
    }
  }
  else if (correspondences_)
  {
    sets.push_back (*correspondences_);
    masks.push_back (-1);
  }
  else if (estimation_)
  {
    estimation_->setInputSource (source);
    estimation_->setInputTarget (target_);
    pcl::Correspondences corrs;
    estimation_->determineCorrespondences (corrs);
    auto* extrema = dynamic_cast<ExtremaCorrespondenceEstimation<PointSource, PointTarget, Scalar>*> (estimation_.get ());
    // The similarity's scale from the extremity geodesics when the estimation measured it: it does
    // not change with the pose, unlike Umeyama's, which wrong pairs bias low (doc/posing.md).
    if (extrema && parameters.estimate_scale && !(parameters.pre_alignment_scale > 0.0))
      parameters.pre_alignment_scale = extremityScale (extrema->getMatcher ());  // 0 = Umeyama's
    std::vector<pcl::CorrespondencesConstPtr> variant_sets;
    if (extrema && test_side_hypotheses_)
      extrema->determineSideHypotheses (variant_sets, masks, side_max_gap_);
    if (!variant_sets.empty ())
    {
      for (const auto& c : variant_sets)
        sets.push_back (*c);
    }
    else if (corrs.empty ())
    {
      error_ = "the correspondence estimation found no correspondences" +
               (extrema ? ": " + extrema->getMessage () : std::string ());
      return (false);
    }
    else
    {
      sets.push_back (corrs);
      // 0: the labelling as chosen by an extrema estimator; -1: a set of unknown origin.
      masks.push_back (extrema && test_side_hypotheses_ && !extrema->getSideHypotheses (side_max_gap_).empty () ? 0 : -1);
    }
  }
  else
  {
    error_ = "no correspondences (setCorrespondences or setCorrespondenceEstimation)";
    return (false);
  }

  // Pose with each; keep the least product of the elastic energy and the mean scan -> mesh distance
  // (doc/posing.md "Left and right undecided"): a wrong variant twists limbs half a turn (more
  // elastic energy) and leaves scan parts unexplained. Not the total energy: the mesh -> cloud
  // springs fade with distance, so a limb left away from the data costs little there.
  GradientFlowResult best_result;
  TriangleMesh best_posed;
  pcl::Correspondences best_used;
  std::string first_error;
  // A partial labelling's other reading of the set being posed (its missing limbs' pairs dropped,
  // or a mirror's label): posed from a copy of the current fit and kept, pose, pairs and fit, only
  // when it fits better; otherwise the current pose is restored. Returns whether it was kept.
  const auto keepIfBetter = [&] (const pcl::Correspondences& set, const GradientFlowParameters& alt_parameters,
                                 CorrespondenceHypothesisFit alt, CorrespondenceHypothesisFit& fit, const char* what,
                                 const char* with, bool converged_only = false) -> bool
  {
    const GradientFlowResult kept_result = result_;
    const TriangleMesh kept_posed = posed_template_;
    const pcl::Correspondences kept_used = used_correspondences_;
    alt.posed = false;
    const bool posed = poseWith (set, *source, scan, alt_parameters, alt);
    if (posed)
    {
      alt.scan_to_mesh = pointToMeshDistances (posed_template_, scan).mean ();
      alt.score = alt.scan_to_mesh * std::max (alt.elastic_energy, 1e-300);
      PCL_INFO ("[autopose::%s::align] %s: fit score %g with %s, %g without\n", getClassName ().c_str (), what, fit.score,
                with, alt.score);
    }
    error_.clear ();
    if (posed && alt.posed && alt.score < fit.score && (!converged_only || result_.converged))
    {
      fit = alt;
      return (true);
    }
    result_ = kept_result;
    posed_template_ = kept_posed;
    used_correspondences_ = kept_used;
    return (false);
  };
  for (std::size_t h = 0; h < sets.size (); ++h)
  {
    CorrespondenceHypothesisFit fit;
    fit.swap_mask = masks[h];
    if (sets.size () > 1)
      PCL_INFO ("[autopose::%s::align] correspondence hypothesis %zu of %zu (left/right variant %d)\n",
                getClassName ().c_str (), h + 1, sets.size (), masks[h]);
    error_.clear ();
    GradientFlowParameters kept_pairs = parameters;
    kept_pairs.limb_drop_pairs_two_missing = false;
    bool ok = poseWith (sets[h], *source, scan, kept_pairs, fit);
    // Three labelled (two limbs missing): posed again with the two limbs' pairs dropped
    // (GradientFlowParameters::limb_drop_pairs_two_missing), the better fit kept, as between
    // left/right variants: the descriptor of three distances tells the arms apart when they are
    // free and confuses them when both hands lie against the body, and only the fit tells which.
    const bool two_missing =
        std::count_if (sets[h].begin (), sets[h].end (), [] (const pcl::Correspondence& c) { return c.distance == 0.0f; }) == 3;
    if (ok && (sets.size () > 1 || (two_missing && parameters.limb_drop_pairs_two_missing && parameters.limb_directions > 0)))
    {
      fit.scan_to_mesh = pointToMeshDistances (posed_template_, scan).mean ();
      fit.score = fit.scan_to_mesh * std::max (fit.elastic_energy, 1e-300);
    }
    if (ok && two_missing && parameters.limb_drop_pairs_two_missing && parameters.limb_directions > 0)
    {
      CorrespondenceHypothesisFit dropped = fit;
      dropped.limb_pairs_dropped = true;  // poseWith fails (nothing kept) when no pair was dropped
      keepIfBetter (sets[h], parameters, dropped, fit, "two missing limbs", "their pairs");
    }
    // ... and with only the three labels (every extension pair dropped; the cloud and the limb
    // searches place the rest), the better fit kept: under heavy noise even the head-and-feet
    // labelling's few extension pairs (on the lower legs) are tens of mm off and hold the body
    // where the arms cannot be searched free (held-out crossed arms sigma 15-25 mm: 6 -> 3
    // failures of 13, doc/posing.md "Two missing limbs at high noise").
    if (ok && two_missing && parameters.limb_drop_pairs_two_missing && parameters.limb_labels_only_two_missing &&
        parameters.limb_directions > 0)
    {
      CorrespondenceHypothesisFit labels_only = fit;
      labels_only.limb_pairs_dropped = true;  // the limbs' pairs are among those dropped
      labels_only.extension_pairs_dropped = true;
      // Only a converged pose: with three springs the initial alignment can creep to the iteration
      // limit (crossed arms sigma 5 mm, hands withheld), and the other poses already are.
      keepIfBetter (sets[h], parameters, labels_only, fit, "two missing limbs", "the extension pairs", true);
    }
    // Four labelled (one missing): also posed without the label of the missing tip's mirror (a
    // missing right hand: the left hand's), as a three-labelling with both limbs searched; the
    // better fit kept (GradientFlowParameters::limb_mirror_hypothesis, doc/posing.md "Two missing
    // limbs"): a hand tucked against the body often has its partner close by, whose own pairs
    // then hold the missing arm wrong.
    const bool one_missing =
        std::count_if (sets[h].begin (), sets[h].end (), [] (const pcl::Correspondence& c) { return c.distance == 0.0f; }) == 4;
    if (ok && one_missing && parameters.limb_mirror_hypothesis && parameters.limb_directions > 0 && bundle_ &&
        bundle_->template_mesh.numVertices () > 0)
    {
      if (!(sets.size () > 1))
      {
        fit.scan_to_mesh = pointToMeshDistances (posed_template_, scan).mean ();
        fit.score = fit.scan_to_mesh * std::max (fit.elastic_energy, 1e-300);
      }
      const TriangleMesh& tm = bundle_->template_mesh;
      std::vector<std::size_t> label_rows;
      Eigen::MatrixX3d tips (4, 3);
      for (std::size_t j = 0; j < sets[h].size () && label_rows.size () < 4; ++j)
      {
        const pcl::Correspondence& c = sets[h][j];
        if (c.distance == 0.0f && c.index_query >= 0 && static_cast<std::size_t> (c.index_query) < source->size ())
        {
          const auto& q = (*source)[c.index_query];
          tips.row (static_cast<Eigen::Index> (label_rows.size ())) << q.x, q.y, q.z;
          label_rows.push_back (j);
        }
      }
      LimbRegion missing;
      if (label_rows.size () == 4)
        geodesicLimbRegion (tm, std::vector<int> (), tips, Eigen::MatrixX3d (0, 3), parameters.limb_root_fraction,
                            parameters.limb_joint_fraction, missing);
      // Arms only (the template stands Y up: a foot's tip lies at the bottom): a missing foot's
      // mirror is the other foot, whose label the legs need (arms_raised with the right foot's
      // label removed: 44.5 -> 47.3 mm vertex RMS when the fit chose the pose without the left's).
      const double floor = tm.vertices.col (1).minCoeff (), height = tm.vertices.col (1).maxCoeff () - floor;
      const bool arm = missing.tip.allFinite () && missing.tip (1) - floor > 0.25 * height;
      const int mirror = label_rows.size () == 4 && arm ? mirrorTip (tm, tips, missing.tip) : -1;
      if (mirror >= 0)
      {
        pcl::Correspondences three;
        for (std::size_t j = 0; j < sets[h].size (); ++j)
          if (j != label_rows[static_cast<std::size_t> (mirror)])
            three.push_back (sets[h][j]);
        GradientFlowParameters alt_parameters = parameters;
        alt_parameters.limb_drop_pairs_two_missing = false;
        alt_parameters.limb_denoise_sigmas = 0.0;  // the four-labelled case posed as measured before
        alt_parameters.limb_report_unplaced = false;  // and reported as before (four labelled)
        if (keepIfBetter (three, alt_parameters, fit, fit, "one missing limb", "the mirror's label"))
          fit.mirror_label_dropped = true;
      }
    }
    if (!ok)
    {
      fit.error = error_;
      if (first_error.empty ())
        first_error = error_;
      if (sets.size () > 1)
        PCL_WARN ("[autopose::%s::align] hypothesis %zu not posed: %s\n", getClassName ().c_str (), h + 1, error_.c_str ());
    }
    hypothesis_fits_.push_back (fit);
    if (ok && (chosen_hypothesis_ < 0 || fit.score < hypothesis_fits_[static_cast<std::size_t> (chosen_hypothesis_)].score))
    {
      chosen_hypothesis_ = static_cast<int> (h);
      if (sets.size () > 1)
      {
        best_result = result_;
        best_posed = posed_template_;
        best_used = used_correspondences_;
      }
    }
  }
  if (chosen_hypothesis_ < 0)
  {
    error_ = first_error.empty () ? "no correspondence set could be posed" : first_error;
    return (false);
  }
  error_.clear ();
  if (sets.size () > 1)
  {
    result_ = best_result;
    posed_template_ = best_posed;
    used_correspondences_ = best_used;
  }

  if (detail_.rounds > 0)
    fitSurfaceDetail (posed_template_, scan, detail_);
  displacements_ = (result_.positions - bundle.volume.vertices).template cast<float> ();
  // Fitness as pcl::Registration: mean squared distance target -> posed template (surface).
  const Eigen::VectorXd d = pointToMeshDistances (posed_template_, scan);
  fitness_ = d.squaredNorm () / static_cast<double> (d.size ());
  converged_ = result_.converged;
  if (result_.inverted_tetrahedra > 0)
    PCL_WARN ("[autopose::%s::align] %d inverted control tetrahedra at the end (of %ld)\n", getClassName ().c_str (),
              result_.inverted_tetrahedra, static_cast<long> (bundle.volume.numTetrahedra ()));
  if (!converged_)
    PCL_WARN ("[autopose::%s::align] not converged within %d iterations per stage\n", getClassName ().c_str (),
              parameters_.max_iterations_per_stage);
  if (!result_.unplaced_limbs.empty ())
    PCL_WARN ("[autopose::%s::align] %zu missing limb(s) with data on the scan that no search could place: the pose "
              "is likely wrong there (getResult ().unplaced_limbs)\n", getClassName ().c_str (), result_.unplaced_limbs.size ());
  return (true);
}

template <typename PointSource, typename PointTarget, typename Scalar> bool
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::poseWith (const pcl::Correspondences& input,
                                                                             const PointCloudSource& source,
                                                                             const Eigen::MatrixX3d& scan,
                                                                             const GradientFlowParameters& parameters,
                                                                             CorrespondenceHypothesisFit& fit)
{
  const TemplateBundle& bundle = *bundle_;
  used_correspondences_.clear ();
  pcl::Correspondences corrs = input;
  for (const auto& rejector : rejectors_)
  {
    pcl::CorrespondencesPtr in (new pcl::Correspondences (corrs));
    rejector->setInputCorrespondences (in);
    rejector->getCorrespondences (corrs);
  }
  for (const auto& c : corrs)
    if (c.index_query >= 0 && static_cast<std::size_t> (c.index_query) < source.size () && c.index_match >= 0 &&
        static_cast<std::size_t> (c.index_match) < target_->size ())
      used_correspondences_.push_back (c);
  fit.correspondences = used_correspondences_.size ();
  if (used_correspondences_.size () < 3)
  {
    error_ = "only " + std::to_string (used_correspondences_.size ()) +
             " usable correspondences (need at least 3; are the source and target the ones the "
             "correspondences index?)";
    return (false);
  }

  const Eigen::Index nc = static_cast<Eigen::Index> (used_correspondences_.size ());
  Eigen::MatrixX3d a (nc, 3), b (nc, 3);
  // Pairs with distance 0 (no descriptor mismatch: ExtremaCorrespondenceEstimation's five labelled
  // extremities, as CorrespondenceRejectorExtrema keeps them) are never dropped by the residual
  // rejection: on a large pose change they are the pairs with the largest residual after the
  // rough initial alignment while being right (doc/posing.md, arms_raised).
  std::vector<bool> never_rejected (nc);
  for (Eigen::Index j = 0; j < nc; ++j)
  {
    const auto& c = used_correspondences_[j];
    never_rejected[j] = c.distance == 0.0f;
    const auto& p = source[c.index_query];
    const auto& q = (*target_)[c.index_match];
    a.row (j) << p.x, p.y, p.z;
    b.row (j) << q.x, q.y, q.z;
  }

  GradientFlowSolver solver;
  solver.setParameters (parameters);
  solver.setControlVolume (bundle.volume);
  solver.setTarget (scan);
  {
    // The cloud springs act on about 3,000 template vertices (every k-th), through their mean
    // value weights: enough to cover the surface at a fraction of the template's size.
    const Eigen::Index nt = bundle.weights.weights.rows ();
    const Eigen::Index stride = std::max<Eigen::Index> (1, nt / 3000);
    Eigen::MatrixXf rows ((nt + stride - 1) / stride, bundle.weights.weights.cols ());
    for (Eigen::Index i = 0, r = 0; i < nt; i += stride, ++r)
      rows.row (r) = bundle.weights.weights.row (i);
    solver.setSurfaceSamples (rows);
    // Their rest normals (area-weighted vertex normals of the template) for the normal-line
    // rule of the mesh->cloud springs (GradientFlowParameters::cloud_normal_angle).
    const TriangleMesh& tm = bundle.template_mesh;
    Eigen::MatrixX3d vn;
    areaWeightedVertexNormals (tm, vn);
    if (tm.numVertices () == nt)
    {
      Eigen::MatrixX3d sample_normals (rows.rows (), 3);
      for (Eigen::Index i = 0, r = 0; i < nt; i += stride, ++r)
        sample_normals.row (r) = vn.row (i);
      solver.setSurfaceSampleNormals (sample_normals);
    }
    // The labelled extremities are the distance-0 pairs when there are at most five of them
    // (ExtremaCorrespondenceEstimation's five, or four with one missing); more are not extremity
    // labels (e.g. exact pairs given with distance 0) and get neither search below.
    const auto labelled = std::count (never_rejected.begin (), never_rejected.end (), true);
    if (tm.numVertices () == nt && labelled > 0 && labelled <= 5)
    {
      std::vector<int> sample_vertex, pair;
      for (Eigen::Index i = 0; i < nt; i += stride)
        sample_vertex.push_back (static_cast<int> (i));
      Eigen::MatrixX3d tips (labelled, 3);
      for (Eigen::Index j = 0, t = 0; j < nc; ++j)
        if (never_rejected[j])
        {
          tips.row (t++) = a.row (j);
          pair.push_back (static_cast<int> (j));
        }
      // Missing-limb search (GradientFlowParameters::limb_directions): a partial labelling
      // (four or three labelled extremities) lacks one or two; each limb on the template is the
      // region around the template point farthest from the labelled ones (and the missing one
      // found before it): doc/posing.md "Missing limb search", "Two missing limbs".
      if (parameters.limb_directions > 0 && (labelled == 4 || labelled == 3))
      {
        std::vector<LimbRegion> limbs;
        geodesicLimbRegions (tm, sample_vertex, tips, a, static_cast<int> (5 - labelled), parameters.limb_root_fraction,
                             parameters.limb_joint_fraction, limbs);
        // Two missing (GradientFlowParameters::limb_drop_pairs_two_missing): the extension's
        // descriptor of three distances cannot tell one missing limb from the other (an arm's
        // distances to the head and the feet are nearly the same left and right), so the pairs on
        // the two limbs are dropped before the pre-alignment; the cloud and the search place them.
        if (limbs.size () >= 2 && parameters.limb_drop_pairs_two_missing)
        {
          std::vector<char> drop (static_cast<std::size_t> (nc), 0);
          bool any = false;
          for (LimbRegion& limb : limbs)
          {
            for (int j : limb.pairs)
              any = (drop[static_cast<std::size_t> (j)] = !never_rejected[j]) || any;
            limb.pairs.clear ();
          }
          // The pose with only the three labels (GradientFlowParameters::limb_labels_only_two_missing):
          // every extension pair dropped, not only the limbs'.
          if (fit.extension_pairs_dropped)
            for (Eigen::Index j = 0; j < nc; ++j)
              any = (drop[static_cast<std::size_t> (j)] = !never_rejected[j]) || any;
          if (!any)
          {
            // Nothing on the limbs (ExtremaMatcher extends a head-and-feet labelling off the
            // arms): this pose would repeat the one with the pairs kept.
            fit.limb_pairs_dropped = false;
            fit.extension_pairs_dropped = false;
            error_ = "no correspondence on the missing limbs to drop";
            return (false);
          }
          Eigen::Index kept = 0;
          pcl::Correspondences used;
          for (Eigen::Index j = 0; j < nc; ++j)
            if (!drop[static_cast<std::size_t> (j)])
            {
              a.row (kept) = a.row (j);
              b.row (kept) = b.row (j);
              never_rejected[kept++] = never_rejected[j];
              used.push_back (used_correspondences_[j]);
            }
          a.conservativeResize (kept, 3);
          b.conservativeResize (kept, 3);
          never_rejected.resize (kept);
          used_correspondences_ = used;
          fit.correspondences = used.size ();
          pair.clear ();  // the labelled pairs' rows, renumbered (never dropped)
          for (Eigen::Index j = 0; j < kept; ++j)
            if (never_rejected[j])
              pair.push_back (static_cast<int> (j));
        }
        solver.setMissingLimbs (limbs);
      }
      // Roll search regions (GradientFlowParameters::roll_angles): the samples geodesically near
      // each labelled extremity on the template at rest.
      if (parameters.roll_angles > 0)
      {
        const double size = (tm.vertices.colwise ().maxCoeff () - tm.vertices.colwise ().minCoeff ()).norm ();
        const double radius = parameters.roll_region_radius * size;
        std::vector<RollRegion> regions;
        geodesicRollRegions (tm, sample_vertex, tips, radius, 0.3 * radius, regions);
        for (std::size_t g = 0; g < regions.size (); ++g)
          regions[g].correspondence = pair[g];
        solver.setRollRegions (regions);
      }
    }
  }
  solver.setCorrespondences (a, b, never_rejected);
  {
    // Watchdog: a flow that runs away (seen with a wrong left/right variant on a partial scan,
    // whose twisted limbs invert many tets) ends with an error instead of feeding far-away
    // points to the neighbour search; the hypothesis is then not posed.
    const Eigen::RowVector3d scan_centre = scan.colwise ().mean ();
    const double reach = 4.0 * (scan.colwise ().maxCoeff () - scan.colwise ().minCoeff ()).norm () +
                         2.0 * (bundle.volume.vertices.colwise ().maxCoeff () - bundle.volume.vertices.colwise ().minCoeff ()).norm ();
    const Eigen::Index ns = bundle.volume.num_surface_vertices;
    auto control_cloud = std::make_shared<PointCloudSource> ();
    pcl::Indices src_idx, tgt_idx;
    solver.setObserver ([this, ns, control_cloud, src_idx, tgt_idx, scan_centre, reach] (const GradientFlowIterationInfo& info,
                                                                                      const Eigen::MatrixX3d& x) mutable {
      if (!x.allFinite () || (x.rowwise () - scan_centre).rowwise ().norm ().maxCoeff () > reach)
        throw InputError ("the gradient flow diverged (stage " + std::to_string (info.stage) + ", iteration " +
                          std::to_string (info.iteration) + "): control vertices left the scan's neighbourhood");
      if (!update_visualizer_)
        return;
      control_cloud->resize (ns);
      for (Eigen::Index i = 0; i < ns; ++i)
      {
        (*control_cloud)[i].x = static_cast<float> (x (i, 0));
        (*control_cloud)[i].y = static_cast<float> (x (i, 1));
        (*control_cloud)[i].z = static_cast<float> (x (i, 2));
      }
      update_visualizer_ (*control_cloud, src_idx, *target_, tgt_idx);
    });
  }
  try
  {
    solver.solve (result_);
  }
  catch (const pcl::PCLException& e)
  {
    error_ = e.what ();
    return (false);
  }

  posed_template_.faces = bundle.template_mesh.faces;
  bundle.weights.apply (result_.positions, posed_template_.vertices);
  fit.posed = true;
  fit.energy = result_.energy_history.empty () ? 0.0 : result_.energy_history.back ();
  fit.elastic_energy = result_.elastic_energy;
  fit.inverted_tetrahedra = result_.inverted_tetrahedra;
  return (true);
}

template <typename PointSource, typename PointTarget, typename Scalar> void
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::align (PointCloudSource& output)
{
  output.clear ();
  if (!computePose ())
  {
    PCL_ERROR ("[autopose::%s::align] %s\n", getClassName ().c_str (), error_.c_str ());
    converged_ = false;
    return;
  }
  output.resize (posed_template_.numVertices ());
  for (Eigen::Index i = 0; i < posed_template_.numVertices (); ++i)
  {
    output[i].x = static_cast<float> (posed_template_.vertices (i, 0));
    output[i].y = static_cast<float> (posed_template_.vertices (i, 1));
    output[i].z = static_cast<float> (posed_template_.vertices (i, 2));
  }
  output.width = static_cast<std::uint32_t> (output.size ());
  output.height = 1;
  output.is_dense = true;
}

template <typename PointSource, typename PointTarget, typename Scalar> void
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::align (pcl::PolygonMesh& output)
{
  output = pcl::PolygonMesh ();
  if (!computePose ())
  {
    PCL_ERROR ("[autopose::%s::align] %s\n", getClassName ().c_str (), error_.c_str ());
    converged_ = false;
    return;
  }
  toPolygonMesh (posed_template_, output);
}

template <typename PointSource, typename PointTarget, typename Scalar> TriangleMesh
NonRigidGradientFlowRegistration<PointSource, PointTarget, Scalar>::getPosedControlMesh () const
{
  TriangleMesh m;
  if (!bundle_ || result_.positions.rows () == 0)
    return m;
  m.faces = bundle_->control_mesh.faces;
  m.vertices = result_.positions.topRows (bundle_->volume.num_surface_vertices);
  return m;
}

} // namespace registration
} // namespace autopose
