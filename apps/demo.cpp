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
#include "apps/fit.h"
#include "apps/map_build.h"
#include "apps/scene_render.h"
#include "apps/report/text_report.h"
#include "synth/core/clock.h"
#include "net/checkpoint.h"
#include "synth/core/format_error.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

// What the demo adds to its recipe: the place's size and the map's feature budget (the recipe holds what follows).
struct DemoPlace {
  const char* setting;
  const char* recipe;
  int train_frames, test_frames;  // 0: the preset's
  int max_features;
};

DemoPlace place_for(const DemoOptions& o) {
  // The default fits ten minutes of a 2-core CPU (the cpu recipe: assets/recipes/cpu.json says why).
  if (o.full) return {"full (the paper's settings)", "paper", 0, 0, 8192};
  if (o.tiny) return {"tiny (a check, not a measurement)", "tiny", 24, 6, 1000};
  return {"demo", "cpu", 0, 0, 4000};
}

using synth::Clock;
using synth::seconds_since;

void stage(int n, const char* what) {
  std::printf("\n[%d/6] %s\n", n, what);
  std::fflush(stdout);
}

}  // namespace

int run_demo(const DemoOptions& o) {
  if (o.full && o.tiny) throw std::invalid_argument("demo: --full and --tiny exclude each other");
  if (o.training_seeds < 1 || o.training_seeds > 100) {
    throw std::invalid_argument("demo: expected 1 to 100 training seeds, found " + std::to_string(o.training_seeds));
  }
  const DemoPlace p = place_for(o);
  const fs::path root(o.output);
  const std::string scene = (root / "scene").string(), ws = (root / "workspace").string();
  const fs::path reports = root / "reports";
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_empty(root, ec) && !fs::exists(reports / "demo.json", ec)) {
    throw std::invalid_argument(o.output + ": expected a new folder or an earlier demo's, found other files");
  }
  const auto t0 = Clock::now();
  std::printf("sppnet demo (%s): %s, then `sppnet fit --recipe %s --compare` on the workspace it builds%s\n", p.setting,
              o.preset.c_str(), p.recipe,
              o.training_seeds > 1 ? (", " + std::to_string(o.training_seeds) + " pairs of models").c_str() : "");

  stage(1, "rendering the place: a training path and a test path that leaves it");
  fs::remove_all(scene, ec);
  RenderOptions r;
  r.preset = o.preset;
  r.output = scene;
  r.train = p.train_frames;
  r.test = p.test_frames;
  r.seed = o.seed;
  const RenderSummary rendered = render_scene(r);

  stage(2, "building the map from the training images (SIFT, matching, triangulation with the known poses)");
  MapOptions m;
  m.input = scene;
  m.output = ws;
  m.force = true;
  m.sift.max_features = p.max_features;
  const MapSummary mapped = build_map(m);

  // Stages 3 to 6 are `sppnet fit`'s, so that the demo shows what a user gets on their own place.
  FitRequest f;
  f.workspace = ws;
  f.recipe = p.recipe;
  f.compare = true;
  f.seed = o.seed;
  f.training_seeds = o.training_seeds;
  f.steps = o.steps;
  f.synthetic_steps = o.synthetic_steps ? o.synthetic_steps : o.steps;
  f.reports = reports.string();
  f.first_stage = 3;
  f.stages = 6;
  const nlohmann::json fit = run_fit(f);

  // demo.json: the evaluation's document with what the demo adds, as before `fit` existed.
  nlohmann::json doc = fit["evaluation"];
  const nlohmann::json& recipe = fit["recipe"];
  const nlohmann::json& train = recipe["train"];
  const nlohmann::json& real = fit["models"]["real-only"];
  const nlohmann::json& both = fit["models"]["real+synthetic"];
  doc["demo"] = {{"setting", p.setting},
                 {"recipe", p.recipe},
                 {"preset", o.preset},
                 {"grid", train.value("grid", 0)},
                 {"width", train.value("width", 1.0)},
                 {"batch", train.value("batch", 300)},
                 {"steps", real["steps"]},
                 {"warmup_steps", real["warmup_steps"]},
                 {"lr_step_steps", real["lr_step_steps"]},
                 {"real_only_section", recipe["real-only"]},  // what the real-only model changes: the strongest found
                 {"synthetic_steps", both["steps"]},
                 {"synthetic_warmup_steps", both["warmup_steps"]},
                 {"synthetic_lr_step_steps", both["lr_step_steps"]},
                 {"lr", train.value("lr", 1e-3)},
                 {"dropout", train.value("dropout", 0.5)},
                 {"per_pose", recipe["synth"].value("per-pose", 50)},
                 {"fill_uncovered_grid", recipe["synth"].value("fill-uncovered", 0)},  // 0: no fill
                 {"synth_section", recipe["synth"]},  // the synthesis settings, as the recipe gave them
                 {"encodings", recipe["eval"].value("encodings", 1)},
                 {"seed", o.seed},
                 {"train_frames", rendered.train},
                 {"test_frames", rendered.test},
                 {"map_points", mapped.points},
                 {"synthetic_views", fit["counts"]["synthetic_views"]},
                 {"synthetic_nearest_camera_m", both["synthetic_nearest_camera_m"]},
                 {"median_position_reduction", fit["median_position_reduction"]},
                 {"median_rotation_reduction", fit["median_rotation_reduction"]},
                 {"single_encoding", fit["single_encoding"]},
                 {"diagnosis", fit["diagnosis"]},
                 {"realism", fit["realism"]},
                 {"training_seeds", fit["training_seeds"]},
                 {"fit", (reports / "fit.json").string()},
                 {"seconds", {{"render", rendered.seconds},
                              {"map", mapped.seconds},
                              {"synth", fit["seconds"]["synth"]},
                              {"train_real", fit["seconds"]["train_real"]},
                              {"train_synthetic", fit["seconds"]["train_synthetic"]},
                              {"total", seconds_since(t0)}}}};
  const std::string json_path = (reports / "demo.json").string();
  write_text_atomically(json_path, doc.dump(2) + "\n");
  std::printf("report: %s\ntotal time: %.0f s\n", json_path.c_str(), seconds_since(t0));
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
