#include "apps/eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "apps/bad_input.h"
#include "apps/eval_frames_csv.h"
#include "apps/map_matched_keypoints.h"
#include "apps/model_file.h"
#include "apps/pnp_baseline.h"
#include "apps/pose_metrics.h"
#include "apps/query_images.h"
#include "apps/svg_plot.h"
#include "apps/text_report.h"
#include "net/checkpoint.h"
#include "net/predictor.h"
#include "runtime/context.h"
#include "synth/format_error.h"
#include "synth/synthesis/views_at_poses.h"
#include "synth/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::max(std::chrono::duration<double>(Clock::now() - start).count(), 1e-9);
}

// A model to evaluate: its file, its name (the file's stem) and the checkpoint read from it.
struct ModelInput {
  std::string path, name;
  net::Checkpoint checkpoint;
};

// One row of the table and one curve of the plot: a model's or the baseline's per-view errors.
struct Series {
  std::string name;
  std::vector<double> position_m, rotation_deg;
  std::vector<Eigen::Vector3d> camera_error_m;  // ĉ − c in the true camera's axes (NaN when not localized)
  PoseMetrics metrics;
};

struct ReportPaths {
  std::vector<std::string> model_csv;  // per model, in order
  std::string baseline_csv, svg;
};

// See "Report paths" in eval.h.
ReportPaths report_paths(const EvalRequest& r, const std::vector<ModelInput>& models) {
  const fs::path base = r.csv.empty() ? fs::path(r.workspace) / "reports" /
                                            (r.views == "test" ? "eval.csv" : "eval_" + r.views + ".csv")
                                      : fs::path(r.csv);
  auto beside = [&](const std::string& suffix) {
    return (base.parent_path() / (base.stem().string() + "_" + suffix)).string();
  };
  ReportPaths p;
  for (const ModelInput& m : models) p.model_csv.push_back(models.size() == 1 ? base.string() : beside(m.name + ".csv"));
  p.baseline_csv = beside(std::string(kBaselinePnp) + ".csv");
  p.svg = beside("cdf.svg");
  return p;
}

// Every model file read and checked, and their names distinct from each other and from the baseline's.
std::vector<ModelInput> load_models(const EvalRequest& r) {
  std::vector<std::string> paths = r.models;
  if (paths.empty()) paths.push_back("");  // load_model's default
  std::vector<ModelInput> models;
  std::map<std::string, std::string> path_of_name;
  if (!r.baseline.empty()) path_of_name[r.baseline] = "the baseline";
  for (std::string path : paths) {
    net::Checkpoint checkpoint = load_model(r.workspace, path);
    const std::string name = fs::path(path).stem().string();
    const auto [it, fresh] = path_of_name.try_emplace(name, path);
    if (!fresh) {
      throw std::invalid_argument(path + ": a model is named by its file's stem, and \"" + name +
                                  "\" already names " + it->second + "; copy one of them to another name");
    }
    models.push_back({path, name, std::move(checkpoint)});
  }
  return models;
}

FrameErrors frame_errors(const Series& s) { return {s.position_m, s.rotation_deg, s.camera_error_m}; }

Series series(std::string name, const std::vector<synth::View>& views, std::span<const synth::Pose* const> poses) {
  Series s{std::move(name), {}, {}, {}, {}};
  for (size_t i = 0; i < views.size(); ++i) {
    const bool failed = poses[i] == nullptr;
    s.position_m.push_back(failed ? INFINITY : synth::position_error(views[i].pose, *poses[i]));
    s.rotation_deg.push_back(failed ? INFINITY : synth::rotation_error_deg(views[i].pose, *poses[i]));
    s.camera_error_m.push_back(failed ? Eigen::Vector3d::Constant(NAN)
                                      : synth::position_error_in_camera(views[i].pose, *poses[i]));
  }
  s.metrics = pose_metrics(s.position_m, s.rotation_deg);
  return s;
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string accuracy_key(const Threshold& t) {
  char key[48];
  std::snprintf(key, sizeof key, "%gm_%gdeg", t.position_m, t.rotation_deg);
  return key;
}

// The position error along the true camera's axes over the localized views: per axis the median of |error| (how
// far off) and the mean (which way off, e.g. pulled along the optical axis towards the training path).
nlohmann::json camera_axes_json(const Series& s) {
  nlohmann::json median_abs = nlohmann::json::array(), signed_mean = nlohmann::json::array();
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> magnitude, value;
    for (const Eigen::Vector3d& e : s.camera_error_m) {
      if (!e.allFinite()) continue;
      magnitude.push_back(std::abs(e[axis]));
      value.push_back(e[axis]);
    }
    median_abs.push_back(value.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(magnitude)));
    signed_mean.push_back(value.empty() ? nlohmann::json(nullptr) : nlohmann::json(mean(value)));
  }
  return {{"median_abs", median_abs}, {"mean", signed_mean}};
}

// The statistics every row shares (models and the baseline).
nlohmann::json metrics_json(const Series& s, double seconds) {
  const PoseMetrics& m = s.metrics;
  nlohmann::json acc = nlohmann::json::object(), accuracy = nlohmann::json::array();
  for (const Accuracy& a : m.accuracy) {
    acc[accuracy_key(a.threshold)] = a.fraction;
    accuracy.push_back({{"position_m", a.threshold.position_m},
                        {"rotation_deg", a.threshold.rotation_deg},
                        {"frames", a.frames},
                        {"fraction", a.fraction}});
  }
  return {{"name", s.name},
          {"views", m.views},
          {"median_m", finite_or_null(m.median_position_m)},
          {"median_deg", finite_or_null(m.median_rotation_deg)},
          {"mean_m", finite_or_null(m.mean_position_m)},
          {"mean_deg", finite_or_null(m.mean_rotation_deg)},
          {"acc", acc},
          {"accuracy", accuracy},
          {"camera_axes_m", camera_axes_json(s)},
          {"seconds", seconds},
          {"views_per_s", double(m.views) / seconds}};
}

// Median and mean of a per-view count.
nlohmann::json count_summary(const std::vector<PnpLocalization>& results, size_t PnpLocalization::*field) {
  std::vector<double> v;
  for (const PnpLocalization& r : results) v.push_back(double(r.*field));
  return {{"median", median(v)}, {"mean", mean(v)}};
}

struct ModelOutcome {
  Series series;
  nlohmann::json json;
};

ModelOutcome evaluate_model(rt::Context& ctx, const ModelInput& m, const std::vector<synth::View>& views,
                            const EvalRequest& r, const std::string& csv) {
  const uint32_t batch = uint32_t(std::min<size_t>(r.batch, views.size()));
  net::Predictor predictor(ctx, m.checkpoint,
                           {batch, r.seed, /*contributions=*/false, r.encodings});
  std::vector<const synth::View*> inputs;
  for (const synth::View& v : views) inputs.push_back(&v);
  // One untimed batch first: the first run of a recording pays one-off costs that are not throughput.
  predictor.predict(std::span<const synth::View* const>(inputs).first(batch));
  const auto start = Clock::now();
  const std::vector<net::Prediction> predictions = predictor.predict(inputs);
  const double seconds = seconds_since(start);

  std::vector<const synth::Pose*> poses;
  for (const net::Prediction& p : predictions) poses.push_back(&p.pose);
  ModelOutcome out{series(m.name, views, poses), {}};
  write_text_atomically(csv, model_frames_csv(views, predictions, frame_errors(out.series)));
  out.json = metrics_json(out.series, seconds);
  out.json["model"] = m.path;
  out.json["config"] = config_json(m.checkpoint.config);
  out.json["epoch"] = m.checkpoint.epoch;
  out.json["encodings"] = r.encodings;
  out.json["batch"] = batch;
  out.json["csv"] = csv;
  return out;
}

// The baseline's index of the map's descriptors, built before anything is predicted: a map without descriptors
// is bad input that must not leave the models' reports half written.
struct IndexedMap {
  std::unique_ptr<MapMatcher> matcher;
  double seconds = 0;
};

// The map's descriptors in a kd-tree, for the baseline and for --keypoints map-matched.
IndexedMap index_map(const synth::Workspace& ws, const EvalRequest& r, const PnpOptions& options) {
  const auto start = Clock::now();
  IndexedMap out;
  try {
    out.matcher = std::make_unique<MapMatcher>(ws.map, options.matching);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(r.workspace + ": " + e.what());
  }
  out.seconds = seconds_since(start);
  if (r.notes) {
    std::fprintf(r.notes, "%s: %zu map descriptors of %zu points indexed in %.2f s; matching%s on %d threads\n",
                 r.baseline.empty() ? "map matching" : "baseline pnp", out.matcher->descriptors(),
                 ws.map.points.size(), out.seconds, r.baseline.empty() ? "" : " and RANSAC", cv::getNumThreads());
    if (r.views == "train" && !r.baseline.empty()) {
      std::fprintf(r.notes, "note: the training views are the map's own, so the baseline matches their own "
                   "observations\n");
    }
    std::fflush(r.notes);
  }
  return out;
}

ModelOutcome evaluate_pnp(const synth::Workspace& ws, const IndexedMap& indexed, const PnpOptions& options,
                          const std::vector<synth::View>& views, const std::string& csv) {
  const MapMatcher& matcher = *indexed.matcher;
  std::vector<const synth::View*> inputs;
  for (const synth::View& v : views) inputs.push_back(&v);
  const auto start = Clock::now();
  const std::vector<PnpLocalization> results = localize_views_with_pnp(matcher, ws.map, inputs, options);
  const double seconds = seconds_since(start);

  std::vector<const synth::Pose*> poses;
  size_t localized = 0;
  for (const PnpLocalization& p : results) {
    poses.push_back(p.localized ? &p.pose : nullptr);
    localized += p.localized;
  }
  ModelOutcome out{series(kBaselinePnp, views, poses), {}};
  write_text_atomically(csv, baseline_frames_csv(views, results, frame_errors(out.series)));
  out.json = metrics_json(out.series, seconds);
  out.json["localized"] = localized;
  out.json["failures"] = views.size() - localized;
  out.json["matches_per_view"] = count_summary(results, &PnpLocalization::matches);
  out.json["inliers_per_view"] = count_summary(results, &PnpLocalization::inliers);
  out.json["map_descriptors"] = matcher.descriptors();
  out.json["index_seconds"] = indexed.seconds;
  out.json["threads"] = cv::getNumThreads();
  out.json["settings"] = {{"ratio", options.matching.ratio},
                          {"kd_trees", options.matching.trees},
                          {"checks", options.matching.checks},
                          {"reprojection_px", options.reprojection_px},
                          {"ransac_iterations", options.iterations},
                          {"confidence", options.confidence},
                          {"min_inliers", options.min_inliers}};
  out.json["csv"] = csv;
  return out;
}

std::string number(double v, const char* format) {
  if (!std::isfinite(v)) return "inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void print_table(const std::vector<const ModelOutcome*>& rows, const nlohmann::json& doc) {
  const std::vector<Accuracy>& thresholds = rows.front()->series.metrics.accuracy;
  int name_width = 16;  // wider for long model names, so that the columns stay aligned
  for (const ModelOutcome* row : rows) name_width = std::max(name_width, int(row->series.name.size()));
  std::printf("%-*s %21s %21s  %s\n", name_width, "", "position error (m)", "rotation error (deg)",
              "frames within (position and rotation, inclusive)");
  std::printf("%-*s %10s %10s %10s %10s", name_width, "", "median", "mean", "median", "mean");
  for (const Accuracy& a : thresholds) {
    char bounds[48];
    std::snprintf(bounds, sizeof bounds, "%g m, %g deg", a.threshold.position_m, a.threshold.rotation_deg);
    std::printf(" %13s", bounds);
  }
  std::printf(" %10s\n", "views/s");
  for (const ModelOutcome* row : rows) {
    const PoseMetrics& m = row->series.metrics;
    std::printf("%-*s %10s %10s %10s %10s", name_width, row->series.name.c_str(), number(m.median_position_m, "%.4f").c_str(),
                number(m.mean_position_m, "%.4f").c_str(), number(m.median_rotation_deg, "%.3f").c_str(),
                number(m.mean_rotation_deg, "%.3f").c_str());
    for (const Accuracy& a : m.accuracy) std::printf(" %11.1f %%", 100 * a.fraction);
    std::printf(" %10.1f\n", row->json["views_per_s"].get<double>());
  }
  std::printf("position error along the true camera's axes, median |error| (mean error):\n");
  for (const ModelOutcome* row : rows) {
    const nlohmann::json& axes = row->json["camera_axes_m"];
    std::printf("  %-*s", name_width, row->series.name.c_str());
    const char* axis_names[] = {"x (right)", "y (down)", "z (forward)"};
    for (int axis = 0; axis < 3; ++axis) {
      const nlohmann::json &m = axes["median_abs"][axis], &e = axes["mean"][axis];
      std::printf("  %s %s m (%s)", axis_names[axis], m.is_number() ? number(m.get<double>(), "%.3f").c_str() : "-",
                  e.is_number() ? number(e.get<double>(), "%+.3f").c_str() : "-");
    }
    std::printf("\n");
  }
  for (const nlohmann::json& m : doc["models"]) {
    std::printf("%s: %s, batch %u (views/s after a warm-up batch); per-frame errors: %s\n",
                m["name"].get<std::string>().c_str(), m["model"].get<std::string>().c_str(),
                m["batch"].get<unsigned>(), m["csv"].get<std::string>().c_str());
  }
  if (doc.contains("baseline")) {
    const nlohmann::json& b = doc["baseline"];
    std::printf("%s: descriptor matching and PnP RANSAC; %zu of %zu views not localized (fewer than %zu matches or "
                "inliers), counted with infinite errors; per view %g matches, %g inliers (median); per-frame: %s\n",
                kBaselinePnp, b["failures"].get<size_t>(), b["views"].get<size_t>(),
                b["settings"]["min_inliers"].get<size_t>(), b["matches_per_view"]["median"].get<double>(),
                b["inliers_per_view"]["median"].get<double>(), b["csv"].get<std::string>().c_str());
  }
  std::printf("CDF plot: %s\n", doc["svg"].get<std::string>().c_str());
}

// The test poses as synthetic views (synth's pipeline at each pose, realism included, `synth`'s default settings
// for the workspace's kind of scene); a pose the pruning rejects is left out, and said.
std::vector<synth::View> synthetic_test_views(const synth::Workspace& ws, const EvalRequest& r) {
  synth::SynthesisOptions o =
      synth::synthesis_options_for(ws.scene.kind == synth::SceneKind::outdoor, ws.scene.metres_per_unit);
  o.seed = r.seed;
  synth::ViewsAtPoses at;
  try {
    at = synth::synthesize_at_poses(ws.map, ws.test, o);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(r.workspace + ": " + e.what());
  }
  if (at.views.empty()) {
    throw std::invalid_argument(r.workspace + ": no test pose gave a synthetic view (every one was pruned: inside "
                                "or near the map's points, or too few projected points)");
  }
  if (r.notes && !at.rejected.empty()) {
    std::fprintf(r.notes, "note: %zu of %zu test poses gave no synthetic view (pruned) and are left out\n",
                 at.rejected.size(), ws.test.size());
  }
  return std::move(at.views);
}

}  // namespace

nlohmann::json run_eval(const EvalRequest& r) {
  if (r.views != "test" && r.views != "train" && r.views != kViewsSyntheticTest) {
    throw std::invalid_argument("eval: views \"" + r.views + "\": expected test, train or " + kViewsSyntheticTest);
  }
  if (!r.baseline.empty() && r.baseline != kBaselinePnp) {
    throw std::invalid_argument("eval: baseline \"" + r.baseline + "\": expected " + kBaselinePnp);
  }
  const bool map_matched = r.keypoints == kKeypointsMapMatched;
  if (!map_matched && r.keypoints != "all") {
    throw std::invalid_argument("eval: keypoints \"" + r.keypoints + "\": expected all or " + kKeypointsMapMatched);
  }
  if (r.batch == 0) throw std::invalid_argument("eval: batch 0: expected at least one view per batch");
  const synth::Workspace ws = synth::read_workspace(r.workspace);
  const bool train = r.views == "train";
  if ((train ? ws.map.views : ws.test).empty()) {
    throw std::invalid_argument(r.workspace + ": expected " + (train ? "train" : "test") +
                                " views to evaluate, found none" +
                                (train ? "" : " (imported without a test list?); evaluate the training views with "
                                              "--views train"));
  }
  const std::vector<ModelInput> models = load_models(r);
  const ReportPaths paths = report_paths(r, models);
  // A report that cannot be written is found now, not after every model has predicted.
  for (const std::string& csv : paths.model_csv) check_output_file(csv);
  if (!r.baseline.empty()) check_output_file(paths.baseline_csv);
  check_output_file(paths.svg);

  const std::vector<synth::View> synthesised = r.views == kViewsSyntheticTest ? synthetic_test_views(ws, r)
                                                                               : std::vector<synth::View>{};
  const std::vector<synth::View>& views = train ? ws.map.views : r.views == "test" ? ws.test : synthesised;

  rt::Context ctx;
  if (r.notes) {
    // The model's configuration rules; a grid other than the workspace's is allowed but said.
    for (const ModelInput& m : models) print_model(r.notes, m.path, m.checkpoint, ws.scene.grid);
    std::fprintf(r.notes, "%s views: %zu, batch %u on %s\n", r.views.c_str(), views.size(),
                 unsigned(std::min<size_t>(r.batch, views.size())), ctx.info().name.c_str());
    std::fflush(r.notes);
  }
  const PnpOptions pnp_options;
  const IndexedMap indexed = r.baseline.empty() && !map_matched ? IndexedMap{} : index_map(ws, r, pnp_options);
  const MatchedKeypoints matched = map_matched ? keep_map_matched_keypoints(*indexed.matcher, views) : MatchedKeypoints{};
  if (map_matched && r.notes) {
    std::fprintf(r.notes, "keypoints: the models see the %zu of %zu (%.0f %%) that match a map point\n", matched.kept,
                 matched.keypoints, matched.keypoints ? 100.0 * double(matched.kept) / double(matched.keypoints) : 0.0);
    std::fflush(r.notes);
  }
  const std::vector<synth::View>& model_views = map_matched ? matched.views : views;
  std::vector<ModelOutcome> outcomes;
  for (size_t i = 0; i < models.size(); ++i)
    outcomes.push_back(evaluate_model(ctx, models[i], model_views, r, paths.model_csv[i]));
  std::optional<ModelOutcome> baseline;
  if (!r.baseline.empty()) baseline = evaluate_pnp(ws, indexed, pnp_options, views, paths.baseline_csv);

  std::vector<const ModelOutcome*> rows;
  for (const ModelOutcome& o : outcomes) rows.push_back(&o);
  if (baseline) rows.push_back(&*baseline);
  CdfPanel panels[] = {{"position error", "m", {}}, {"rotation error", "deg", {}}};
  for (const ModelOutcome* row : rows) {
    const Series& s = row->series;
    panels[0].curves.push_back({s.name, cdf_points(s.position_m), s.metrics.median_position_m});
    panels[1].curves.push_back({s.name, cdf_points(s.rotation_deg), s.metrics.median_rotation_deg});
  }
  std::string caption = ws.scene.name + ": " + std::to_string(views.size()) + " " + r.views + " views";
  for (const ModelOutcome* row : rows) caption += (row == rows.front() ? ", " : " vs ") + row->series.name;
  write_text_atomically(paths.svg, cdf_plot_svg(panels, caption));

  nlohmann::json doc = {{"workspace", r.workspace}, {"view_set", r.views},      {"keypoints", r.keypoints},
                        {"views", views.size()},
                        {"seed", r.seed},           {"device", ctx.info().name}, {"svg", paths.svg},
                        {"models", nlohmann::json::array()}};
  for (const ModelOutcome& o : outcomes) doc["models"].push_back(o.json);
  if (baseline) doc["baseline"] = baseline->json;
  if (r.print_table) print_table(rows, doc);
  return doc;
}

void add_eval_command(CLI::App& app) {
  struct Args {
    EvalRequest request;
    bool json = false;
  };
  auto* a = new Args;  // lives as long as the App (the process)
  EvalRequest& r = a->request;
  CLI::App* cmd = app.add_subcommand("eval", "pose errors of trained models (and a PnP baseline) on a workspace's "
                                             "test views");
  cmd->add_option("workspace", r.workspace, "the workspace folder")->required();
  cmd->add_option("--model", r.models,
                  "model file, repeatable: one row each, named by the file's stem (default: WS/models/model.sppc)");
  cmd->add_option("--baseline", r.baseline, "also localize by descriptor matching and PnP RANSAC")
      ->check(CLI::IsMember({std::string(kBaselinePnp)}));
  cmd->add_option("--views", r.views,
                 "which views to predict: test, train, or synthetic-test (the test poses as synthetic views from the "
                 "map, realism included: the synthetic domain's error next to the real images)")
      ->check(CLI::IsMember({"test", "train", kViewsSyntheticTest}));
  cmd->add_option("--keypoints", r.keypoints,
                  "the models' input: all keypoints, or map-matched (only those matching a map point by "
                  "descriptor, as the baseline matches: how much error the keypoints the map lacks cause)")
      ->check(CLI::IsMember({"all", kKeypointsMapMatched}));
  cmd->add_option("--batch", r.batch, "views per prediction batch (lowered to the number of views)")
      ->check(CLI::Range(1, 4096));
  // A negative seed is refused, not wrapped round into another seed without a word.
  cmd->add_option("--encodings", r.encodings, kEncodingsHelp)->check(CLI::Range(1, 1024));
  cmd->add_option("--seed", r.seed, "seed of the grid encoder's keypoint choice per cell")
      ->check(CLI::Validator(
          [](std::string& v) {
            return v.find('-') == std::string::npos ? std::string() : "must be a non-negative integer, not " + v;
          },
          "UINT", "non-negative"));
  cmd->add_flag("--json", a->json, "print one JSON document");
  cmd->add_option("--csv", r.csv,
                  "per-frame CSV of a lone model (default: WS/reports/eval.csv); other models' CSVs, the "
                  "baseline's and the CDF plot go beside it");
  // Bad workspaces, models and report paths end as "error: …" with status 2.
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError>([a] {
    EvalRequest r = a->request;
    r.notes = a->json ? stderr : stdout;  // --json keeps stdout one JSON document
    r.print_table = !a->json;
    const nlohmann::json doc = run_eval(r);
    if (a->json) std::printf("%s\n", doc.dump(2).c_str());
  }));
}

}  // namespace sppnet::apps
