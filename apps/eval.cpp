#include "apps/eval.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/bad_input.h"
#include "apps/model_file.h"
#include "apps/pose_metrics.h"
#include "apps/svg_plot.h"
#include "apps/text_report.h"
#include "net/checkpoint.h"
#include "net/predictor.h"
#include "runtime/context.h"
#include "synth/format_error.h"
#include "synth/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

struct EvalArgs {
  std::string workspace, model, views = "test", csv;
  uint32_t batch = 32;
  uint64_t seed = 0;
  bool json = false;
};

// One line per view: its name, true and predicted pose, both errors and the grid cells its keypoints filled.
std::string frames_csv(const std::vector<synth::View>& views, const std::vector<net::Prediction>& predictions,
                       const std::vector<double>& position_m, const std::vector<double>& rotation_deg) {
  std::string s =
      "name,true_x,true_y,true_z,pred_x,pred_y,pred_z,true_qw,true_qx,true_qy,true_qz,pred_qw,pred_qx,pred_qy,pred_qz,"
      "position_error_m,rotation_error_deg,filled_cells\n";
  for (size_t i = 0; i < views.size(); ++i) {
    const synth::Pose &t = views[i].pose, &p = predictions[i].pose;
    s += csv_field(views[i].name);
    for (const Eigen::Vector3d* c : {&t.c, &p.c}) {
      for (int i = 0; i < 3; ++i) s += "," + exact((*c)[i]);
    }
    for (const Eigen::Quaterniond* q : {&t.q, &p.q}) {
      for (double v : {q->w(), q->x(), q->y(), q->z()}) s += "," + exact(v);
    }
    s += "," + exact(position_m[i]) + "," + exact(rotation_deg[i]) + "," + std::to_string(predictions[i].filled_cells);
    s += "\n";
  }
  return s;
}

// Where the reports go: --csv, else WS/reports/eval.csv (eval_train.csv for the training views); the plot beside
// the CSV, named after it: eval.csv → eval_cdf.svg.
std::pair<std::string, std::string> report_paths(const EvalArgs& a) {
  const fs::path csv =
      a.csv.empty() ? fs::path(a.workspace) / "reports" / (a.views == "test" ? "eval.csv" : "eval_train.csv") : fs::path(a.csv);
  const fs::path svg = csv.parent_path() / (csv.stem().string() + "_cdf.svg");
  return {csv.string(), svg.string()};
}

void print_table(const PoseMetrics& m, uint32_t batch, double views_per_s, const std::string& csv,
                 const std::string& svg) {
  std::printf("%-22s %12s %12s\n", "", "median", "mean");
  std::printf("%-22s %12.4f %12.4f\n", "position error (m)", m.median_position_m, m.mean_position_m);
  std::printf("%-22s %12.4f %12.4f\n", "rotation error (deg)", m.median_rotation_deg, m.mean_rotation_deg);
  std::printf("accuracy (position and rotation error within, inclusive):\n");
  for (const Accuracy& acc : m.accuracy) {
    char bounds[48];
    std::snprintf(bounds, sizeof bounds, "%g m, %g deg", acc.threshold.position_m, acc.threshold.rotation_deg);
    std::printf("  %-20s %6.1f %%  (%zu of %zu)\n", bounds, 100 * acc.fraction, acc.frames, m.views);
  }
  std::printf("throughput: %.1f views/s (batch %u, after a warm-up batch)\n", views_per_s, batch);
  std::printf("per-frame errors: %s\nCDF plot: %s\n", csv.c_str(), svg.c_str());
}

nlohmann::json metrics_json(const EvalArgs& a, const net::Checkpoint& c, const PoseMetrics& m, uint32_t batch,
                            double seconds, const std::string& device, const std::string& csv,
                            const std::string& svg) {
  nlohmann::json accuracy = nlohmann::json::array();
  for (const Accuracy& acc : m.accuracy) {
    accuracy.push_back({{"position_m", acc.threshold.position_m},
                        {"rotation_deg", acc.threshold.rotation_deg},
                        {"frames", acc.frames},
                        {"fraction", acc.fraction}});
  }
  return {{"model", a.model},
          {"config", config_json(c.config)},
          {"epoch", c.epoch},
          {"view_set", a.views},
          {"seed", a.seed},
          {"views", m.views},
          {"median_position_m", m.median_position_m},
          {"median_rotation_deg", m.median_rotation_deg},
          {"mean_position_m", m.mean_position_m},
          {"mean_rotation_deg", m.mean_rotation_deg},
          {"accuracy", accuracy},
          {"batch", batch},
          {"seconds", seconds},
          {"views_per_s", double(m.views) / seconds},
          {"device", device},
          {"csv", csv},
          {"svg", svg}};
}

void eval(EvalArgs& a) {
  const synth::Workspace ws = synth::read_workspace(a.workspace);
  const bool test = a.views == "test";
  const std::vector<synth::View>& views = test ? ws.test : ws.map.views;
  if (views.empty()) {
    throw std::invalid_argument(a.workspace + ": expected " + a.views + " views to evaluate, found none" +
                                (test ? " (imported without a test list?); evaluate the training views with "
                                        "--views train"
                                      : ""));
  }
  const net::Checkpoint model = load_model(a.workspace, a.model);
  const uint32_t batch = uint32_t(std::min<size_t>(a.batch, views.size()));
  const auto [csv, svg] = report_paths(a);

  // The model's configuration rules; a grid other than the workspace's is allowed but said.
  FILE* notes = a.json ? stderr : stdout;  // --json keeps stdout one JSON document
  print_model(notes, a.model, model, ws.scene.grid);

  rt::Context ctx;
  net::Predictor predictor(ctx, model.config, model.state, {batch, a.seed, /*contributions=*/false});
  std::vector<const synth::View*> inputs;
  for (const synth::View& v : views) inputs.push_back(&v);
  if (!a.json) {
    std::printf("%s views: %zu, batch %u on %s\n", a.views.c_str(), views.size(), batch, ctx.info().name.c_str());
    std::fflush(stdout);
  }
  // One untimed batch first: the first run of a recording pays one-off costs that are not throughput.
  predictor.predict(std::span<const synth::View* const>(inputs).first(batch));
  const auto start = std::chrono::steady_clock::now();
  const std::vector<net::Prediction> predictions = predictor.predict(inputs);
  const double seconds =
      std::max(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1e-9);

  std::vector<double> position(views.size()), rotation(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    position[i] = synth::position_error(views[i].pose, predictions[i].pose);
    rotation[i] = synth::rotation_error_deg(views[i].pose, predictions[i].pose);
  }
  const PoseMetrics m = pose_metrics(position, rotation);

  write_text_atomically(csv, frames_csv(views, predictions, position, rotation));
  const CdfPanel panels[] = {{"position error", "m", cdf_points(position), m.median_position_m},
                             {"rotation error", "deg", cdf_points(rotation), m.median_rotation_deg}};
  write_text_atomically(svg, cdf_plot_svg(panels, ws.scene.name + ": " + std::to_string(m.views) + " " + a.views +
                                                     " views, " + fs::path(a.model).filename().string()));

  if (a.json) {
    std::printf("%s\n", metrics_json(a, model, m, batch, seconds, ctx.info().name, csv, svg).dump(2).c_str());
  } else {
    print_table(m, batch, double(m.views) / seconds, csv, svg);
  }
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto* a = new EvalArgs;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand("eval", "pose errors of a trained model on a workspace's test views");
  cmd->add_option("workspace", a->workspace, "the workspace folder")->required();
  cmd->add_option("--model", a->model, "model file (default: WS/models/model.sppc)");
  cmd->add_option("--views", a->views, "which views to predict")->check(CLI::IsMember({"test", "train"}));
  cmd->add_option("--batch", a->batch, "views per prediction batch (lowered to the number of views)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--seed", a->seed, "seed of the grid encoder's keypoint choice per cell");
  cmd->add_flag("--json", a->json, "print one JSON document");
  cmd->add_option("--csv", a->csv, "per-frame CSV (default: WS/reports/eval.csv; the CDF plot goes beside it)");
  // Bad workspaces, models and report paths end as "error: …" with status 2.
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError>([a] { eval(*a); }));
}

}  // namespace sppnet::apps
