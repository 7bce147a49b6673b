#pragma once
// What `sppnet eval` runs on a set of views, each timed: a trained model's predictions, the PnP baseline's
// localizations (with the map's descriptor index built first), and the synthetic views at the test poses.
// Formatting the results (CSV, JSON, the table) is apps/report/'s; choosing and naming the files is the verb's.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/evaluation/map_matcher.h"
#include "apps/evaluation/pnp_baseline.h"
#include "net/checkpoint.h"
#include "net/predictor.h"
#include "runtime/context.h"
#include "synth/core/scene.h"
#include "synth/io/workspace.h"
#include "synth/synthesis/views_at_poses.h"

namespace sppnet::apps {

struct TimedPredictions {
  std::vector<net::Prediction> predictions;
  uint32_t batch = 0;    // views per batch, lowered to the number of views
  double seconds = 0;    // after one untimed warm-up batch
};

// Every view predicted by `model` (the grid encoder seeded `seed`, `encodings` keypoint choices averaged).
TimedPredictions predict_views(rt::Context& ctx, const net::Checkpoint& model, const std::vector<synth::View>& views,
                               uint32_t batch, uint64_t seed, uint32_t encodings);

// The map's descriptors in a kd-tree, for the baseline and for --keypoints map-matched. Built before anything is
// predicted: a map without descriptors is bad input (std::invalid_argument naming `workspace`) that must not leave
// the models' reports half written.
struct IndexedMap {
  std::unique_ptr<MapMatcher> matcher;
  double seconds = 0;
};
IndexedMap index_map(const synth::Workspace& ws, const std::string& workspace, const PnpOptions& options);

struct TimedLocalizations {
  std::vector<PnpLocalization> results;
  double seconds = 0;
};
TimedLocalizations localize_with_pnp(const IndexedMap& indexed, const synth::Map& map,
                                     const std::vector<synth::View>& views, const PnpOptions& options);

// The test poses as synthetic views (synth's pipeline at each pose, realism included, with `options`: those the
// workspace's synthetic views were made with); a pose the pruning rejects is left out and said on `notes`.
// std::invalid_argument naming `workspace` when no pose gives a view.
synth::ViewsAtPoses synthetic_test_views(const synth::Workspace& ws, const std::string& workspace,
                                         const synth::SynthesisOptions& options, std::FILE* notes);

}  // namespace sppnet::apps
