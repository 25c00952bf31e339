// The fit figures of a posing as lines of text for people.
#include <autopose/registration/posing_pipeline.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace autopose {
namespace registration {

namespace {

/** Appends one printf-formatted line. */
void
line (std::string& out, const char* format, ...)
{
  char buffer[1024];
  va_list args;
  va_start (args, format);
  std::vsnprintf (buffer, sizeof (buffer), format, args);
  va_end (args);
  out += buffer;
  out += '\n';
}

const char*
variantName (int swap_mask)
{
  return swap_mask == 0 ? "as labelled" : swap_mask == 1 ? "hands swapped" : swap_mask == 2 ? "feet swapped" : "hands and feet swapped";
}

void
variantLines (const PoseResult& r, const std::function<std::string (double)>& length, std::string& out)
{
  const auto& fits = r.choice.fits;
  if (fits.size () < 2)
    return;
  for (std::size_t h = 0; h < fits.size (); ++h)
  {
    const CorrespondenceHypothesisFit& f = fits[h];
    if (!f.posed)
      line (out, "  variant %d (%s): not posed: %s", f.swap_mask, variantName (f.swap_mask), f.error.c_str ());
    else if (f.raced_out)
      line (out, "  variant %d (%s): dropped at the race checkpoint (early score %.4g), score estimated %.4g", f.swap_mask,
            variantName (f.swap_mask), f.early_score, f.score);
    else
      line (out, "  variant %d (%s): elastic energy %.4g, scan -> mesh %s, score %.4g%s", f.swap_mask,
            variantName (f.swap_mask), f.elastic_energy, length (f.scan_to_mesh).c_str (), f.score,
            static_cast<int> (h) == r.choice.chosen_primary ? "  <- kept" : "");
  }
}

/** The searches between the flow's stages: rolls of the labelled regions, missing limbs. */
void
searchLines (const GradientFlowResult& flow, std::string& out)
{
  if (!flow.roll_searches.empty ())
  {
    std::string turned;
    for (const auto& roll : flow.roll_searches)
      if (roll.turned)
      {
        char text[96];
        std::snprintf (text, sizeof (text), " (%.0f deg, score %.2f of the current)", roll.angle,
                       roll.score_current > 0.0 ? roll.score_best / roll.score_current : 0.0);
        turned += text;
      }
    line (out, "  roll search of %zu labelled region(s): %d turned%s", flow.roll_searches.size (), flow.turned_regions,
          turned.c_str ());
  }
  std::vector<LimbSearchResult> limbs = flow.limb_searches;
  if (limbs.empty () && flow.limb_search.starts > 0)
    limbs.push_back (flow.limb_search);
  for (std::size_t i = 0; i < limbs.size (); ++i)
  {
    const std::string which = limbs.size () > 1 ? " " + std::to_string (i + 1) + " of " + std::to_string (limbs.size ()) : "";
    line (out, "  missing-limb search%s on %d unexplained scan points: %s (score %.3g, the current placement %.3g)",
          which.c_str (), limbs[i].unexplained_points, limbs[i].placed ? "limb placed" : "limb left where the flow put it",
          limbs[i].score_best, limbs[i].score_current);
  }
}

/** The pose's confidence and what the scan supports of it (doc/verification.md). */
void
supportLines (const PoseResult& r, const std::function<std::string (double)>& length, std::string& out)
{
  if (r.competitor_swap_mask >= 0)
    line (out, "  pose confidence %.2f: the best competing reading (variant %d, %s) scores %.2f x the kept one's", r.pose_confidence,
          r.competitor_swap_mask, variantName (r.competitor_swap_mask),
          r.pose_confidence < 1.0 ? 1.0 / (1.0 - r.pose_confidence) : 0.0);
  else if (r.chosenFit ())
    line (out, "  pose confidence %.2f (the labelling's: no competing reading was posed)", r.pose_confidence);
  if (!r.front_back.reversed_part.empty ())
    line (out, "  front/back: %s", r.front_back.reason.c_str ());
  else if (std::isfinite (r.front_back.head_twist_degrees))
    line (out, "  front/back: knees and elbows bend their own way, head and thighs within %.0f degrees of the chest",
          std::max ({r.front_back.head_twist_degrees, r.front_back.thigh_twist_degrees[0], r.front_back.thigh_twist_degrees[1]}));
  if (r.vertex_supported.empty ())
    return;
  std::string parts;
  for (int e = 0; e < kNumExtremities; ++e)
  {
    const double share = r.extremity_support[static_cast<std::size_t> (e)];
    if (!(share == share))
      continue;
    char text[64];
    std::snprintf (text, sizeof (text), "%s%s %.0f %%", parts.empty () ? "" : ", ", extremityName (e), 100.0 * share);
    parts += text;
  }
  line (out, "  supported by the scan (a scan point within %s): %.0f %% of the surface; near the extremities: %s%s",
        length (r.support_distance).c_str (), 100.0 * r.supported_fraction, parts.c_str (),
        r.supported_fraction < 0.9 ? " (the rest is the template's guess)" : "");
}

} // namespace

std::string
poseReport (const PoseResult& r, const std::function<std::string (double)>& length)
{
  std::string out;
  if (r.side_undecided)
    line (out, "  left and right are undecided (side confidence %.2f): posed %zu left/right variants, kept the best fit",
          r.side_confidence, r.choice.fits.size ());
  if (!r.choice.hypotheses.empty ())
    line (out, "  %zu correspondences (confidence %.2f)", r.choice.hypotheses.front ().correspondences.pairs.size (),
          r.confidence);
  variantLines (r, length, out);
  const CorrespondenceHypothesisFit* kept = r.chosenFit ();
  if (!kept)
    return out;
  const GradientFlowResult& f = r.flow;
  line (out,
        "  %d + %d iterations (step %.3g), %s, scale %.3f, %d correspondences rejected after the initial alignment, %d by "
        "the re-check after the first cloud stage%s, %d plastic rounds",
        f.iterations[0], f.iterations[1], f.time_step, r.converged ? "converged" : "NOT converged", f.scale,
        f.rejected_correspondences, f.rechecked_correspondences,
        f.recheck_reverted ? " (re-checked flow fitted worse: reverted)" : "", f.plastic_rounds);
  searchLines (f, out);
  if (kept->mirror_label_dropped)
    line (out, "  kept the pose without the other hand's label (both arms searched): it fits better");
  if (kept->extension_pairs_dropped)
    line (out, "  kept the pose with only the three labelled extremities' correspondences: it fits better");
  else if (kept->limb_pairs_dropped)
    line (out, "  kept the pose without the missing limbs' correspondences: it fits better");
  for (const std::string& w : r.warnings)
    line (out, "  warning: %s", w.c_str ());
  supportLines (r, length, out);
  return out;
}

} // namespace registration
} // namespace autopose
