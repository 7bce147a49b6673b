#include "apps/eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>

#include "apps/bad_input.h"
#include "apps/cli_common.h"
#include "apps/recipe/recipe.h"
#include "apps/synth.h"
#include "apps/evaluation/error_series.h"
#include "apps/evaluation/localization_runs.h"
#include "apps/evaluation/map_matched_keypoints.h"
#include "apps/evaluation/model_file.h"
#include "apps/evaluation/pnp_baseline.h"
#include "apps/evaluation/realism_report.h"
#include "apps/evaluation/query_images.h"
#include "apps/report/eval_frames_csv.h"
#include "apps/report/eval_table.h"
#include "apps/report/svg_plot.h"
#include "apps/report/text_report.h"
#include "apps/workspace/stale_files.h"
#include "apps/workspace/synthetic_views.h"
#include "net/checkpoint.h"
#include "net/predictor.h"
#include "runtime/context.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

struct EvalShare {
  std::string workspace;                            // the workspace its contents belong to (the first one asked)
  IndexedMap indexed;                               // no matcher until an evaluation needs the index
  std::map<std::string, MatchedKeypoints> matched;  // by matched_views_key()
};

std::shared_ptr<EvalShare> make_eval_share() { return std::make_shared<EvalShare>(); }

namespace {

// A model to evaluate: its file, its name (the file's stem) and the checkpoint read from it.
struct ModelInput {
  std::string path, name;
  net::Checkpoint checkpoint;
};

struct ReportPaths {
  std::vector<std::string> model_csv;  // per model, in order
  std::string baseline_csv, svg;
  std::string realism_json, realism_csv;  // --views synthetic-test only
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
  p.realism_json = beside("realism.json");
  p.realism_csv = beside("realism.csv");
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

// An evenly spaced sample of at most `max_views` of the workspace's synthetic training views, each rebuilt as the
// trainer draws it (its stored noise seed): what a real+synthetic model was fitted to.
struct SyntheticSample {
  std::vector<synth::View> views;
  size_t available = 0;  // views in synth.views
};
SyntheticSample sample_synthetic_views(const synth::Workspace& ws, const std::string& workspace, uint32_t max_views) {
  const std::unique_ptr<net::ViewSource> source = open_synthetic_views(workspace, ws);
  SyntheticSample out;
  out.available = source->size();
  const size_t n = std::min<size_t>(max_views, out.available);
  out.views.reserve(n);
  synth::View scratch;
  for (size_t i = 0; i < n; ++i) out.views.push_back(source->view(i * out.available / n, scratch));
  return out;
}

FrameErrors frame_errors(const ErrorSeries& s) { return {s.position_m, s.rotation_deg, s.camera_error_m}; }

// One row of the table and one curve of the plot: a model's or the baseline's errors and its JSON record.
struct ModelOutcome {
  ErrorSeries series;
  nlohmann::json json;
};

ModelOutcome evaluate_model(rt::Context& ctx, const ModelInput& m, const std::vector<synth::View>& views,
                            const EvalRequest& r, const std::string& csv) {
  const TimedPredictions run = predict_views(ctx, m.checkpoint, views, r.batch, r.seed, r.encodings);
  std::vector<const synth::Pose*> poses;
  for (const net::Prediction& p : run.predictions) poses.push_back(&p.pose);
  ModelOutcome out{error_series(m.name, views, poses), {}};
  write_text_atomically(csv, model_frames_csv(views, run.predictions, frame_errors(out.series)));
  out.json = metrics_json(out.series, run.seconds);
  out.json["model"] = m.path;
  out.json["config"] = config_json(m.checkpoint.config);
  out.json["epoch"] = m.checkpoint.epoch;
  out.json["encodings"] = r.encodings;
  out.json["batch"] = run.batch;
  out.json["csv"] = csv;
  return out;
}

// The map's descriptor index, said on the notes.
IndexedMap index_map_noted(const synth::Workspace& ws, const EvalRequest& r, const PnpOptions& options) {
  IndexedMap out = index_map(ws, r.workspace, options);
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

// The map's index: the share's (built on first use) or, without one, `own`.
const IndexedMap& shared_index(const synth::Workspace& ws, const EvalRequest& r, const PnpOptions& options,
                               IndexedMap& own) {
  if (!r.share) return own = index_map_noted(ws, r, options);
  if (!r.share->indexed.matcher) r.share->indexed = index_map_noted(ws, r, options);
  return r.share->indexed;
}

// What the evaluated views depend on besides the workspace: the set, and the seed of the synthetic views at the
// test poses or the size of the synthetic training sample.
std::string matched_views_key(const EvalRequest& r) {
  if (r.views == kViewsSyntheticTest) return r.views + " seed " + std::to_string(r.seed);
  if (r.views == kViewsSynthetic) return r.views + " max " + std::to_string(r.max_views);
  return r.views;
}

// `views` reduced to their map-matched keypoints: the share's copy (matched on first use) or, without one, `own`.
const MatchedKeypoints& shared_matched(const IndexedMap& indexed, const std::vector<synth::View>& views,
                                       const EvalRequest& r, MatchedKeypoints& own) {
  if (!r.share) return own = keep_map_matched_keypoints(*indexed.matcher, views);
  const auto [it, fresh] = r.share->matched.try_emplace(matched_views_key(r));
  if (fresh) it->second = keep_map_matched_keypoints(*indexed.matcher, views);
  return it->second;
}

ModelOutcome evaluate_pnp(const synth::Workspace& ws, const IndexedMap& indexed, const PnpOptions& options,
                          const std::vector<synth::View>& views, const std::string& csv) {
  const TimedLocalizations run = localize_with_pnp(indexed, ws.map, views, options);
  std::vector<const synth::Pose*> poses;
  for (const PnpLocalization& p : run.results) poses.push_back(p.localized ? &p.pose : nullptr);
  ModelOutcome out{error_series(kBaselinePnp, views, poses), {}};
  write_text_atomically(csv, baseline_frames_csv(views, run.results, frame_errors(out.series)));
  out.json = baseline_json(out.series, run.results, run.seconds, indexed.matcher->descriptors(), indexed.seconds,
                           options);
  out.json["csv"] = csv;
  return out;
}

}  // namespace

std::vector<bool> map_matched_inputs(const std::string& keypoints, size_t models) {
  std::vector<bool> out;
  std::stringstream list(keypoints);
  for (std::string one; std::getline(list, one, ',');) {
    if (one != "all" && one != kKeypointsMapMatched) {
      throw std::invalid_argument("eval: keypoints \"" + one + "\": expected all or " + kKeypointsMapMatched);
    }
    out.push_back(one == kKeypointsMapMatched);
  }
  if (out.empty() || keypoints.back() == ',') {
    throw std::invalid_argument("eval: keypoints \"" + keypoints + "\": expected all or " + kKeypointsMapMatched +
                                ", or one of them per model separated by commas");
  }
  if (out.size() == 1 && models > 0) out.resize(models, out.front());
  if (models > 0 && out.size() != models) {
    throw std::invalid_argument("eval: keypoints \"" + keypoints + "\": " + std::to_string(out.size()) +
                                " inputs for " + std::to_string(models) + " models (one for all, or one per model)");
  }
  return out;
}

nlohmann::json run_eval(const EvalRequest& r) {
  if (r.views != "test" && r.views != "train" && r.views != kViewsSyntheticTest && r.views != kViewsSynthetic) {
    throw std::invalid_argument("eval: views \"" + r.views + "\": expected test, train, " + kViewsSyntheticTest +
                                " or " + kViewsSynthetic);
  }
  if (r.max_views == 0) throw std::invalid_argument("eval: max-views 0: expected at least one view");
  if (!r.baseline.empty() && r.baseline != kBaselinePnp) {
    throw std::invalid_argument("eval: baseline \"" + r.baseline + "\": expected " + kBaselinePnp);
  }
  const std::vector<bool> matched_input = map_matched_inputs(r.keypoints, r.models.empty() ? 1 : r.models.size());
  const bool map_matched = std::find(matched_input.begin(), matched_input.end(), true) != matched_input.end();
  if (r.batch == 0) throw std::invalid_argument("eval: batch 0: expected at least one view per batch");
  if (r.share) {
    if (r.share->workspace.empty()) r.share->workspace = r.workspace;
    if (r.share->workspace != r.workspace) {
      throw std::logic_error("eval: a share of " + r.share->workspace + " asked to evaluate " + r.workspace);
    }
  }
  const synth::Workspace ws = synth::read_workspace(r.workspace);
  const bool train = r.views == "train", own_synthetic = r.views == kViewsSynthetic;
  if (!own_synthetic && (train ? ws.map.views : ws.test).empty()) {
    throw std::invalid_argument(r.workspace + ": expected " + (train ? "train" : "test") +
                                " views to evaluate, found none" +
                                (train ? "" : " (imported without a test list?); evaluate the training views with "
                                              "--views train"));
  }
  // Read before any model: a workspace without synthetic views is refused first.
  const SyntheticSample own = own_synthetic ? sample_synthetic_views(ws, r.workspace, r.max_views) : SyntheticSample{};
  const std::vector<ModelInput> models = load_models(r);
  const ReportPaths paths = report_paths(r, models);
  // A report that cannot be written is found now, not after every model has predicted.
  for (const std::string& csv : paths.model_csv) check_output_file(csv);
  if (!r.baseline.empty()) check_output_file(paths.baseline_csv);
  check_output_file(paths.svg);
  if (r.views == kViewsSyntheticTest) {
    check_output_file(paths.realism_json);
    check_output_file(paths.realism_csv);
  }
  // Reports of a killed evaluation (NAME.tmp-PID whose process is gone) would otherwise stay for ever. Only the
  // leftovers of these reports' own names: --csv may point into a folder that other programs write in too.
  std::vector<std::string> reports = paths.model_csv;
  reports.push_back(paths.baseline_csv);
  reports.push_back(paths.svg);
  if (r.views == kViewsSyntheticTest) reports.insert(reports.end(), {paths.realism_json, paths.realism_csv});
  for (const std::string& report : reports) {
    const fs::path p(report);
    const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
    for (const std::string& stale : remove_stale_leftovers(dir, p.filename().string()))
      if (r.notes) std::fprintf(r.notes, "removed a killed run's leftover: %s\n", stale.c_str());
  }

  // The synthetic views at the test poses are made as the workspace's synthetic views were (scene.json).
  std::optional<synth::ViewsAtPoses> synthesised;
  std::string made_with;
  if (r.views == kViewsSyntheticTest) {
    synth::SynthesisOptions o = recorded_synthesis_options(ws, &made_with);
    o.seed = r.seed;
    synthesised = synthetic_test_views(ws, r.workspace, o, r.notes);
  }
  const std::vector<synth::View>& views = train                          ? ws.map.views
                                          : own_synthetic                ? own.views
                                          : r.views == kViewsSyntheticTest ? synthesised->views
                                                                         : ws.test;

  rt::Context ctx;
  if (r.notes) {
    // The model's configuration rules; a grid other than the workspace's is allowed but said.
    for (const ModelInput& m : models) print_model(r.notes, m.path, m.checkpoint, ws.scene.grid);
    std::fprintf(r.notes, "%s views: %zu, batch %u on %s\n", r.views.c_str(), views.size(),
                 unsigned(std::min<size_t>(r.batch, views.size())), ctx.info().name.c_str());
    if (own_synthetic) {
      std::fprintf(r.notes, "synthetic training views: %zu of the %zu in synth.views, evenly spaced (--max-views), "
                   "each with its training noise\n", views.size(), own.available);
    }
    std::fflush(r.notes);
  }
  const PnpOptions pnp_options;
  IndexedMap own_index;
  const IndexedMap& indexed =
      r.baseline.empty() && !map_matched ? own_index : shared_index(ws, r, pnp_options, own_index);
  MatchedKeypoints own_matched;
  const MatchedKeypoints& matched = map_matched ? shared_matched(indexed, views, r, own_matched) : own_matched;
  if (map_matched && r.notes) {
    std::string who = "the models";
    if (std::find(matched_input.begin(), matched_input.end(), false) != matched_input.end()) {
      who.clear();
      for (size_t i = 0; i < models.size(); ++i)
        if (matched_input[i]) who += (who.empty() ? "" : ", ") + models[i].name;
      who += " (the others all keypoints)";
    }
    std::fprintf(r.notes, "keypoints: %s see the %zu of %zu (%.0f %%) that match a map point\n", who.c_str(),
                 matched.kept, matched.keypoints,
                 matched.keypoints ? 100.0 * double(matched.kept) / double(matched.keypoints) : 0.0);
    std::fflush(r.notes);
  }
  std::vector<ModelOutcome> outcomes;
  for (size_t i = 0; i < models.size(); ++i) {
    outcomes.push_back(evaluate_model(ctx, models[i], matched_input[i] ? matched.views : views, r, paths.model_csv[i]));
    outcomes.back().json["keypoints"] = matched_input[i] ? kKeypointsMapMatched : "all";
  }
  std::optional<ModelOutcome> baseline;
  if (!r.baseline.empty()) baseline = evaluate_pnp(ws, indexed, pnp_options, views, paths.baseline_csv);

  std::vector<TableRow> rows;
  for (const ModelOutcome& o : outcomes) rows.push_back({o.series, o.json});
  if (baseline) rows.push_back({baseline->series, baseline->json});
  CdfPanel panels[] = {{"position error", "m", {}}, {"rotation error", "deg", {}}};
  for (const TableRow& row : rows) {
    const ErrorSeries& s = row.series;
    panels[0].curves.push_back({s.name, cdf_points(s.position_m), s.metrics.median_position_m});
    panels[1].curves.push_back({s.name, cdf_points(s.rotation_deg), s.metrics.median_rotation_deg});
  }
  std::string caption = ws.scene.name + ": " + std::to_string(views.size()) + " " + r.views + " views";
  for (const TableRow& row : rows) caption += (&row == &rows.front() ? ", " : " vs ") + row.series.name;
  write_text_atomically(paths.svg, cdf_plot_svg(panels, caption));

  nlohmann::json doc = {{"workspace", r.workspace}, {"view_set", r.views},      {"keypoints", r.keypoints},
                        {"views", views.size()},
                        {"seed", r.seed},           {"device", ctx.info().name}, {"svg", paths.svg},
                        {"models", nlohmann::json::array()}};
  if (own_synthetic) doc["views_available"] = own.available;
  for (const ModelOutcome& o : outcomes) doc["models"].push_back(o.json);
  if (baseline) doc["baseline"] = baseline->json;
  if (r.print_table) print_eval_table(rows, doc);
  if (synthesised) {
    // How much the views at the test poses look like the real images there, on the models' grid.
    RealismReport realism = measure_realism(ws.test, *synthesised, uint32_t(models.front().checkpoint.config.grid));
    realism.options = made_with;
    write_text_atomically(paths.realism_json, realism.json().dump(2) + "\n");
    write_text_atomically(paths.realism_csv, realism.csv());
    doc["realism"] = realism.json();
    doc["realism"]["json"] = paths.realism_json;
    doc["realism"]["csv"] = paths.realism_csv;
    if (r.print_table) {
      for (const std::string& line : realism_summary_lines(doc["realism"])) std::printf("%s\n", line.c_str());
      std::printf("realism per view: %s\n", paths.realism_csv.c_str());
    }
  }
  return doc;
}

void bind_eval_options(CLI::App& cmd, EvalRequest& r) {
  cmd.add_option("--baseline", r.baseline, "also localize by descriptor matching and PnP RANSAC")
      ->check(CLI::IsMember({std::string(kBaselinePnp)}));
  const char* advanced = kAdvancedOptions;
  cmd.add_option("--encodings", r.encodings, kEncodingsHelp)->check(CLI::Range(1, 1024))->group(advanced);
  // A negative seed is refused, not wrapped round (apps/cli_common.h checks every unsigned value).
  cmd.add_option("--seed", r.seed, "seed of the grid encoder's keypoint choice per cell")->group(advanced);
  cmd.add_option("--keypoints", r.keypoints,
                 "the models' input: all keypoints, or map-matched (only those matching a map point by "
                 "descriptor, as the baseline matches: how much error the keypoints the map lacks cause); or one "
                 "of the two per model, comma-separated in the models' order")
      ->check([](const std::string& v) {
        try {
          map_matched_inputs(v, 0);
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
        return std::string();
      })
      ->group(advanced);
  cmd.add_option("--batch", r.batch, "views per prediction batch (lowered to the number of views)")
      ->check(CLI::Range(1, 4096))
      ->group(advanced);
}

void add_eval_command(CLI::App& app) {
  struct Args {
    EvalRequest request;
    bool json = false;
    std::string recipe;
  };
  auto* a = new Args;  // lives as long as the App (the process)
  EvalRequest& r = a->request;
  CLI::App* cmd = app.add_subcommand("eval", "pose errors of trained models (and a PnP baseline) on a workspace's "
                                             "test views");
  cmd->add_option("workspace", r.workspace, "the workspace folder")->required();
  add_recipe_option(*cmd, a->recipe);
  cmd->add_option("--model", r.models,
                  "model file, repeatable: one row each, named by the file's stem (default: WS/models/model.sppc)");
  cmd->add_option("--views", r.views,
                 "which views to predict: test, train, synthetic-test (the test poses as synthetic views from the "
                 "map, realism included: the synthetic domain's error next to the real images), or synthetic (the "
                 "workspace's own synthetic training views, as the trainer draws them: the fit on them)")
      ->check(CLI::IsMember({"test", "train", kViewsSyntheticTest, kViewsSynthetic}));
  cmd->add_option("--max-views", r.max_views,
                  "with --views synthetic: at most this many, evenly spaced over synth.views")
      ->check(CLI::Range(1u, 1000000u))
      ->group(kAdvancedOptions);
  bind_eval_options(*cmd, r);
  cmd->add_flag("--json", a->json, "print one JSON document");
  cmd->add_option("--csv", r.csv,
                  "per-frame CSV of a lone model (default: WS/reports/eval.csv); other models' CSVs, the "
                  "baseline's and the CDF plot go beside it");
  // Bad workspaces, models and report paths end as "error: …" with status 2.
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError>([a, cmd] {
    EvalRequest r = a->request;
    r.notes = a->json ? stderr : stdout;  // --json keeps stdout one JSON document
    r.print_table = !a->json;
    apply_verb_recipe(a->recipe, "eval", r.workspace, *cmd, [&](CLI::App& c) { bind_eval_options(c, r); },
                      r.notes);
    const nlohmann::json doc = run_eval(r);
    if (a->json) std::printf("%s\n", doc.dump(2).c_str());
  }));
}

}  // namespace sppnet::apps
