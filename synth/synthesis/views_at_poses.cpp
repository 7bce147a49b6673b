#include "synth/synthesis/views_at_poses.h"

#include <limits>

#include "synth/synthesis/pose_augmentation.h"
#include "synth/synthesis/synthesizer.h"
#include "synth/synthesis/synthetic_view_builder.h"

namespace sppnet::synth {
namespace {

uint32_t nearest_source(const Map& map, const View& v) {
  uint32_t best = 0;
  bool best_shares = false;
  double best_d = std::numeric_limits<double>::infinity();
  for (uint32_t i = 0; i < map.views.size(); ++i) {
    const bool shares = map.views[i].intrinsics == v.intrinsics;
    const double d = (map.views[i].pose.c - v.pose.c).squaredNorm();
    if ((shares && !best_shares) || (shares == best_shares && d < best_d)) best = i, best_shares = shares, best_d = d;
  }
  return best;
}

}  // namespace

ViewsAtPoses synthesize_at_poses(const Map& map, const std::vector<View>& at, const SynthesisOptions& options) {
  check_synthesis_input(map);
  const Synthesizer synthesizer(map, options);
  const SyntheticViewBuilder builder(map);
  ViewsAtPoses out;
  for (std::size_t i = 0; i < at.size(); ++i) {
    // Seeded by the view's name: its random choices do not depend on which other views are asked for.
    const uint32_t source = nearest_source(map, at[i]);
    const Candidate c{source, ~0u, at[i].pose, candidate_seed(options.seed ^ name_hash(at[i].name), source, ~0u)};
    const CandidateResult r = synthesizer.make(c);
    if (r.outcome != CandidateOutcome::kept) {
      out.rejected.push_back(i);
      continue;
    }
    View v;
    builder.build(r.view, v);
    v.name = at[i].name;
    v.test = at[i].test;
    v.train = at[i].train;
    v.synthetic = true;
    out.views.push_back(std::move(v));
    out.kind_counts.push_back({r.projected, r.outliers, r.homography, r.uncovered});
  }
  return out;
}

}  // namespace sppnet::synth
