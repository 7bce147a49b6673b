#include "apps/demo.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/bad_input.h"
#include "apps/comparison/real_vs_synthetic.h"
#include "apps/eval.h"
#include "apps/map_build.h"
#include "apps/scene_render.h"
#include "apps/synth.h"
#include "apps/report/text_report.h"
#include "apps/train.h"
#include "synth/core/clock.h"
#include "net/checkpoint.h"
#include "synth/core/format_error.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

// What one run of the demo does, fixed per setting so that its numbers can be compared between machines.
struct DemoSettings {
  const char* name;
  int train_frames, test_frames;  // 0: the preset's
  int grid;
  double width;
  uint32_t batch;
  uint32_t per_pose;
  uint64_t steps;            // the real-only model's
  uint64_t synthetic_steps;  // the real+synthetic model's
  int max_features;
  float lr, dropout;
  uint32_t encodings;  // random keypoint choices per cell each test pose is averaged over (the paper: 1)
};

DemoSettings settings_for(const DemoOptions& o) {
  // The default fits ten minutes of a 2-core CPU: a network of 1/16 the paper's parameters, whose learning the
  // paper's dropout of 0.5 stalls at this size (so none), and a higher learning rate for the few hundred steps.
  // Each test pose is the mean over 16 random keypoint choices per cell (not in the paper, which draws one): a
  // single choice leaves a model trained to ignore outliers with the noise of the one draw (BENCHMARKS.md).
  // Each model gets the steps its fit needs at this size: the real-only one fits its 100 views in 600 (more give it
  // nothing off the path), the real+synthetic one, with ~50 times the views, is still fitting them then and gets
  // four times the steps (the paper trains both for the same epochs, which gives it ~50 times: BENCHMARKS.md).
  DemoSettings s{"demo", 0, 0, 16, 0.0625, 50, 50, 600, 2400, 4000, 3e-3f, 0.0f, 16};
  if (o.full) s = {"full (the paper's settings)", 0, 0, 32, 1.0, 300, 50, 6000, 6000, 8192, 1e-3f, 0.5f, 16};
  if (o.tiny) s = {"tiny (a check, not a measurement)", 24, 6, 16, 0.0625, 8, 3, 200, 200, 1000, 3e-3f, 0.0f, 2};
  if (o.steps) s.steps = s.synthetic_steps = o.steps;
  if (o.synthetic_steps) s.synthetic_steps = o.synthetic_steps;
  return s;
}

using synth::Clock;
using synth::seconds_since;

void stage(int n, const char* what) {
  std::printf("\n[%d/6] %s\n", n, what);
  std::fflush(stdout);
}

// The same learning-rate schedule for both models, each over its own step budget: one drop ×0.1 after two thirds
// of the steps, counted in steps (an epoch is 2 steps of the real views and ~100 of the real and synthetic ones).
// Both also ramp the learning rate up over the first tenth of the steps (not in the paper): a full-rate Adam start
// can leave every ReLU of the 40-D translation head inactive, a constant position output (seen at width 1/4).
uint32_t lr_drop_step(uint64_t steps) { return uint32_t(std::clamp<uint64_t>(2 * steps / 3, 1, 1u << 30)); }
uint32_t warmup_steps(uint64_t steps) { return uint32_t(std::min<uint64_t>(steps / 10, 1u << 30)); }

TrainSummary train_model(const std::string& ws, const std::string& model, const DemoSettings& s, uint64_t seed,
                         bool synthetic) {
  TrainRequest t;
  t.workspace = ws;
  t.model = model;
  t.grid = s.grid;
  t.width = s.width;
  const uint64_t steps = synthetic ? s.synthetic_steps : s.steps;
  t.steps = steps;
  t.batch = s.batch;
  t.seed = seed;
  t.synthetic = synthetic;
  t.lr = s.lr;
  t.dropout = s.dropout;
  t.lr_step_steps = lr_drop_step(steps);
  t.warmup_steps = warmup_steps(steps);
  t.checkpoint_seconds = 1e9;  // only at the end: the demo never resumes
  return run_train(t);
}

// Model path of the pair trained with `training_seed`: the first pair's are `NAME.sppc`, the others'
// `NAME-seed-S.sppc`.
std::string model_path(const std::string& ws, const char* name, uint64_t training_seed, uint64_t first_seed) {
  const std::string stem =
      training_seed == first_seed ? name : std::string(name) + "-seed-" + std::to_string(training_seed);
  return (fs::path(ws) / "models" / (stem + ".sppc")).string();
}

}  // namespace

int run_demo(const DemoOptions& o) {
  if (o.full && o.tiny) throw std::invalid_argument("demo: --full and --tiny exclude each other");
  if (o.training_seeds < 1 || o.training_seeds > 100) {
    throw std::invalid_argument("demo: expected 1 to 100 training seeds, found " + std::to_string(o.training_seeds));
  }
  const DemoSettings s = settings_for(o);
  const fs::path root(o.output);
  const std::string scene = (root / "scene").string(), ws = (root / "workspace").string();
  const fs::path reports = root / "reports";
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_empty(root, ec) && !fs::exists(reports / "demo.json", ec)) {
    throw std::invalid_argument(o.output + ": expected a new folder or an earlier demo's, found other files");
  }
  const auto t0 = Clock::now();
  const std::string budget =
      s.steps == s.synthetic_steps
          ? std::to_string(s.steps) + " steps per model"
          : std::to_string(s.steps) + " steps of the real-only model and " + std::to_string(s.synthetic_steps) +
                " of the real+synthetic one";
  std::printf("sppnet demo (%s): %s, grid %d, width %g, batch %u, %s, lr %g (rising over the first tenth, ×0.1 "
              "after two thirds), dropout %g, %u candidates per pose, uncovered cells filled from the source image, "
              "test poses averaged over %u keypoint choices%s\n",
              s.name, o.preset.c_str(), s.grid, s.width, s.batch, budget.c_str(), double(s.lr),
              double(s.dropout), s.per_pose, s.encodings,
              o.training_seeds > 1 ? (", " + std::to_string(o.training_seeds) + " pairs of models").c_str() : "");

  stage(1, "rendering the place: a training path and a test path that leaves it");
  fs::remove_all(scene, ec);
  RenderOptions r;
  r.preset = o.preset;
  r.output = scene;
  r.train = s.train_frames;
  r.test = s.test_frames;
  r.seed = o.seed;
  const RenderSummary rendered = render_scene(r);

  stage(2, "building the map from the training images (SIFT, matching, triangulation with the known poses)");
  MapOptions m;
  m.input = scene;
  m.output = ws;
  m.force = true;
  m.sift.max_features = s.max_features;
  const MapSummary mapped = build_map(m);

  stage(3, "synthesising views from the map (paper §4, with occlusion; cells no map point covers are filled)");
  SynthRequest sr;
  sr.workspace = ws;
  sr.options.augmentation.per_pose = s.per_pose;
  sr.options.seed = o.seed;
  // Beyond the paper: the cells of the encoder's grid that no map point covers get unmatched keypoints of the
  // view's source image, as an off-path real image holds features there that the map never saw (BENCHMARKS.md;
  // the source image's rather than any image's: chosen on a validation route, not on the test path).
  sr.options.realism.uncovered_grid = uint32_t(s.grid);
  sr.options.realism.uncovered_from_source = true;
  const synth::SynthesisSummary synthesised = run_synth(sr);

  const std::string real_model = model_path(ws, "real", o.seed, o.seed);
  const std::string synth_model = model_path(ws, "synthetic", o.seed, o.seed);
  // The first pair makes the table; every further pair is trained the same way from the next training seed.
  std::vector<uint64_t> training_seeds;
  for (uint32_t k = 0; k < o.training_seeds; ++k) training_seeds.push_back(o.seed + k);
  const auto train_all = [&](bool synthetic) {
    std::vector<TrainSummary> runs;
    for (const uint64_t t : training_seeds) {
      if (training_seeds.size() > 1) std::printf("-- training seed %llu\n", (unsigned long long)t);
      runs.push_back(train_model(ws, model_path(ws, synthetic ? "synthetic" : "real", t, o.seed), s, t, synthetic));
    }
    return runs;
  };
  const auto seconds_of = [](const std::vector<TrainSummary>& runs) {
    double sum = 0;
    for (const TrainSummary& r : runs) sum += r.seconds;
    return sum;
  };
  stage(4, "training on the real views only");
  const std::vector<TrainSummary> real_runs = train_all(false);
  const TrainSummary& real = real_runs.front();
  stage(5, "training on the real and the synthetic views");
  const std::vector<TrainSummary> synthetic_runs = train_all(true);
  const TrainSummary& synthetic = synthetic_runs.front();

  stage(6, "evaluating both on the test path, next to the PnP baseline (and on their training images)");
  fs::create_directories(reports);
  EvalRequest e;
  e.workspace = ws;
  e.models = {real_model, synth_model};
  e.baseline = kBaselinePnp;
  e.encodings = s.encodings;
  e.csv = (reports / "eval.csv").string();
  nlohmann::json doc = run_eval(e);
  // The same models with the paper's single keypoint choice per cell, for comparison.
  const nlohmann::json single_doc = quiet_eval(e, "test", 1, reports / "eval_single.csv");
  const nlohmann::json diagnosis = diagnose(e, s.encodings, reports, doc);
  const SeedComparison seeds = compare_seeds(
      e, training_seeds, [&](const char* name, uint64_t t) { return model_path(ws, name, t, o.seed); }, s.encodings,
      reports, doc);

  const nlohmann::json& mr = doc["models"][0];
  const nlohmann::json& ms = doc["models"][1];
  const double dm = reduction(mr, ms, "median_m"), dd = reduction(mr, ms, "median_deg");
  const nlohmann::json& sr1 = single_doc["models"][0];
  const nlohmann::json& ss1 = single_doc["models"][1];
  const double dm1 = reduction(sr1, ss1, "median_m"), dd1 = reduction(sr1, ss1, "median_deg");
  const auto number_or_null = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  doc["demo"] = {{"setting", s.name},
                 {"preset", o.preset},
                 {"grid", s.grid},
                 {"width", s.width},
                 {"batch", s.batch},
                 {"steps", s.steps},
                 {"warmup_steps", warmup_steps(s.steps)},
                 {"lr_step_steps", lr_drop_step(s.steps)},
                 {"synthetic_steps", s.synthetic_steps},
                 {"synthetic_warmup_steps", warmup_steps(s.synthetic_steps)},
                 {"synthetic_lr_step_steps", lr_drop_step(s.synthetic_steps)},
                 {"lr", s.lr},
                 {"dropout", s.dropout},
                 {"per_pose", s.per_pose},
                 {"fill_uncovered_grid", s.grid},
                 {"fill_from", sr.options.realism.uncovered_from_source ? "source" : "any"},
                 {"encodings", s.encodings},
                 {"seed", o.seed},
                 {"train_frames", rendered.train},
                 {"test_frames", rendered.test},
                 {"map_points", mapped.points},
                 {"synthetic_views", synthesised.kept},
                 {"synthetic_nearest_camera_m", synthetic.synthetic_nearest_m},
                 {"median_position_reduction", number_or_null(dm)},
                 {"median_rotation_reduction", number_or_null(dd)},
                 {"single_encoding",
                  {{"real", pair_medians(single_doc)["real"]},
                   {"synthetic", pair_medians(single_doc)["synthetic"]},
                   {"median_position_reduction", number_or_null(dm1)},
                   {"median_rotation_reduction", number_or_null(dd1)}}},
                 {"diagnosis", diagnosis},
                 {"training_seeds", seeds.json()},
                 {"seconds", {{"render", rendered.seconds},
                              {"map", mapped.seconds},
                              {"synth", synthesised.seconds},
                              {"train_real", seconds_of(real_runs)},
                              {"train_synthetic", seconds_of(synthetic_runs)},
                              {"total", seconds_since(t0)}}}};
  const std::string json_path = (reports / "demo.json").string();
  write_text_atomically(json_path, doc.dump(2) + "\n");

  print_diagnosis(diagnosis);
  std::printf("\nreal+synthetic against real-only on the test path: median position error %+.0f %%, median "
              "rotation error %+.0f %% (each pose averaged over %u keypoint choices per cell; with the paper's "
              "single choice: %+.0f %%, %+.0f %%)\n",
              -100 * dm, -100 * dd, s.encodings, -100 * dm1, -100 * dd1);  // reduction() is finite or NaN
  if (training_seeds.size() > 1) print_seed_comparison(seeds);
  std::printf("training curves: %s, %s\nerror CDFs: %s\nreport: %s\ntotal time: %.0f s\n", real.loss_svg.c_str(),
              synthetic.loss_svg.c_str(), doc.value("svg", std::string()).c_str(), json_path.c_str(), seconds_since(t0));
  return 0;
}

void add_demo_command(CLI::App& app) {
  auto* o = new DemoOptions;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand(
      "demo", "the whole system on a rendered place: real-only against real+synthetic, next to PnP");
  cmd->add_option("-o,--output", o->output, "output folder (default: demo)");
  cmd->add_option("--preset", o->preset, "the place")->check(CLI::IsMember({"courtyard", "room"}));
  cmd->add_flag("--full", o->full, "the paper's settings (grid 32, width 1, batch 300; hours on a CPU)");
  cmd->add_flag("--tiny", o->tiny, "a few frames and steps: checks that everything runs, measures nothing");
  cmd->add_option("--steps", o->steps, "optimizer steps of each model (default: the setting's)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--synthetic-steps", o->synthetic_steps,
                  "optimizer steps of the real+synthetic model (default: --steps, or the setting's)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--seed", o->seed, "seed of the rendering, synthesis and training");
  cmd->add_option("--training-seeds", o->training_seeds,
                  "train N pairs of models (training seeds --seed up) and report the mean of their medians too "
                  "(each pair takes the time of one)")
      ->check(CLI::Range(1, 100));
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError>([o] { run_demo(*o); }));
}

}  // namespace sppnet::apps
