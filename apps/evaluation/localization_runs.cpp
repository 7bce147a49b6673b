#include "apps/evaluation/localization_runs.h"

#include <algorithm>
#include <span>
#include <stdexcept>

#include "synth/core/clock.h"
#include "synth/synthesis/views_at_poses.h"

namespace sppnet::apps {

namespace {

// Never 0, so that a rate per second stays finite.
double seconds_since(synth::Clock::time_point start) { return std::max(synth::seconds_since(start), 1e-9); }

}  // namespace

TimedPredictions predict_views(rt::Context& ctx, const net::Checkpoint& model, const std::vector<synth::View>& views,
                               uint32_t batch, uint64_t seed, uint32_t encodings) {
  TimedPredictions out;
  out.batch = uint32_t(std::min<size_t>(batch, views.size()));
  net::Predictor predictor(ctx, model, {out.batch, seed, /*contributions=*/false, encodings});
  std::vector<const synth::View*> inputs;
  for (const synth::View& v : views) inputs.push_back(&v);
  // One untimed batch first: the first run of a recording pays one-off costs that are not throughput.
  predictor.predict(std::span<const synth::View* const>(inputs).first(out.batch));
  const auto start = synth::Clock::now();
  out.predictions = predictor.predict(inputs);
  out.seconds = seconds_since(start);
  return out;
}

IndexedMap index_map(const synth::Workspace& ws, const std::string& workspace, const PnpOptions& options) {
  const auto start = synth::Clock::now();
  IndexedMap out;
  try {
    out.matcher = std::make_unique<MapMatcher>(ws.map, options.matching);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(workspace + ": " + e.what());
  }
  out.seconds = seconds_since(start);
  return out;
}

TimedLocalizations localize_with_pnp(const IndexedMap& indexed, const synth::Map& map,
                                     const std::vector<synth::View>& views, const PnpOptions& options) {
  std::vector<const synth::View*> inputs;
  for (const synth::View& v : views) inputs.push_back(&v);
  TimedLocalizations out;
  const auto start = synth::Clock::now();
  out.results = localize_views_with_pnp(*indexed.matcher, map, inputs, options);
  out.seconds = seconds_since(start);
  return out;
}

synth::ViewsAtPoses synthetic_test_views(const synth::Workspace& ws, const std::string& workspace,
                                         const synth::SynthesisOptions& options, std::FILE* notes) {
  synth::ViewsAtPoses at;
  try {
    at = synth::synthesize_at_poses(ws.map, ws.test, options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(workspace + ": " + e.what());
  }
  if (at.views.empty()) {
    throw std::invalid_argument(workspace + ": no test pose gave a synthetic view (every one was pruned: inside "
                                "or near the map's points, or too few projected points)");
  }
  if (notes && !at.rejected.empty()) {
    std::fprintf(notes, "note: %zu of %zu test poses gave no synthetic view (pruned) and are left out\n",
                 at.rejected.size(), ws.test.size());
  }
  return at;
}

}  // namespace sppnet::apps
