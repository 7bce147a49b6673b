#pragma once
// `sppnet eval WS …`: predicts every test (or training, or synthetic-at-the-test-poses, or a sample of the workspace's
// own synthetic training) view of a workspace with one or more trained models and,
// when asked, localizes them with the geometric baseline (descriptor matching + PnP, pnp_baseline.h); reports each
// one's median/mean errors, accuracy at the usual thresholds and throughput in one table, writes a per-frame CSV
// per model and for the baseline, and ONE CDF plot with a curve for each.
// Registered by the `sppnet` executable only (it reads workspaces, which sppnet-bench does not link).
//
// Report paths: the CSV of a lone model is `csv` (default WS/reports/eval.csv, eval_train.csv for the training
// views); with several models, each one's is named after it beside that path (eval_<name>.csv); the baseline's is
// eval_pnp.csv and the plot eval_cdf.svg, likewise; with --views synthetic-test the realism report (how much the
// synthetic views look like the real test images, apps/evaluation/realism_report.h) is eval_synthetic-test_realism.json
// and .csv. A model is named by its file's stem, so two models of one stem
// are refused. Everything is read and checked before anything is predicted or written.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace sppnet::apps {

inline constexpr const char* kBaselinePnp = "pnp";
// The test poses as synthetic views made from the map (synth/synthesis/views_at_poses.h): next to the real test
// images they separate what the synthetic domain costs from what the fit costs.
inline constexpr const char* kViewsSyntheticTest = "synthetic-test";
// The workspace's own synthetic training views (WS/synth.views), rebuilt as the trainer draws them: the fit on the
// synthetic domain, which is most of what a real+synthetic model trains on (the real training views' fit is
// `train`). An evenly spaced sample of at most EvalRequest::max_views, since a workspace may hold ~10^5.
inline constexpr const char* kViewsSynthetic = "synthetic";
// `--keypoints map-matched`: the models see only the keypoints that match a map point (map_matched_keypoints.h).
inline constexpr const char* kKeypointsMapMatched = "map-matched";

// What several evaluations of one workspace share (fit's passes): the map's descriptor index and each view set
// reduced to its map-matched keypoints, built by the first evaluation that needs them (indexing the courtyard's map
// takes ~2 s, matching 200 views ~15 s). Its contents belong to one workspace; another is refused.
struct EvalShare;
std::shared_ptr<EvalShare> make_eval_share();

struct EvalRequest {
  std::string workspace;
  std::vector<std::string> models;  // model files; empty: the workspace's default model (WS/models/model.sppc)
  std::string views = "test";       // "test", "train", kViewsSyntheticTest or kViewsSynthetic
  uint32_t max_views = 1000;        // kViewsSynthetic: at most this many, evenly spaced over synth.views
  uint32_t batch = 32;              // views per prediction batch (lowered to the number of views)
  uint64_t seed = 0;                // the grid encoder's keypoint choice per cell
  uint32_t encodings = 1;           // keypoint choices averaged per view (net::PredictOptions::encodings)
  std::string csv;                  // see "Report paths" above; empty: the default
  std::string baseline;             // "" (none) or kBaselinePnp
  std::string keypoints = "all";    // "all" or kKeypointsMapMatched, for every model or comma-separated one per
                                    // model (the models' input; the baseline sees all)
  FILE* notes = stdout;             // model lines and progress; nullptr: none
  bool print_table = true;          // the table (and report paths) on stdout; false: quiet
  std::shared_ptr<EvalShare> share; // nullptr: this evaluation indexes and matches for itself
};

// Runs the evaluation and returns the document `eval --json` prints:
//   {"workspace", "view_set", "keypoints" (as asked: "all", "map-matched" or one per model), "views",
//    "views_available" (kViewsSynthetic: how many synth.views holds), "seed", "device", "svg",
//    "models": [{"name", "model", "config", "epoch", "encodings", "keypoints" (this model's input: "all" or
//                "map-matched"), "median_m", "median_deg", "mean_m", "mean_deg",
//                "acc": {"0.25m_2deg": fraction, …}, "accuracy": [{"position_m", "rotation_deg", "frames",
//                "fraction"}, …], "camera_axes_m": {"median_abs": [x, y, z], "mean": [x, y, z]},
//                "batch", "seconds", "views_per_s", "csv"}, …],
//    "baseline": {"name": "pnp", the same statistics, "localized", "failures", "matches_per_view",
//                 "inliers_per_view", the matching and RANSAC settings, "csv"}}   (only when a baseline ran)
// Errors of views the baseline did not localize are +∞, so a median or mean that is infinite is null in JSON.
// Bad input (workspace, model, options) is std::invalid_argument, synth::FormatError or net::CheckpointError.
nlohmann::json run_eval(const EvalRequest& request);

// Each model's input by `keypoints` (EvalRequest::keypoints): true where it sees the map-matched keypoints only.
// One value applies to all `models`; a list must hold one per model. `models` 0 checks the text only.
std::vector<bool> map_matched_inputs(const std::string& keypoints, size_t models);

// Declares eval's recipe fields (the baseline, the encoding's draws and seed, keypoints, batch) on `cmd`, bound to
// `r` (a recipe's "eval" section is applied through them).
void bind_eval_options(CLI::App& cmd, EvalRequest& r);

void add_eval_command(CLI::App& app);

}  // namespace sppnet::apps
