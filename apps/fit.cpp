#include "apps/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apps/bad_input.h"
#include "apps/comparison/real_vs_synthetic.h"
#include "apps/eval.h"
#include "apps/evaluation/map_matcher.h"
#include "apps/evaluation/realism_report.h"
#include "apps/recipe/recipe.h"
#include "apps/report/eval_table.h"
#include "apps/report/text_report.h"
#include "apps/synth.h"
#include "apps/train.h"
#include "net/checkpoint.h"
#include "runtime/context.h"
#include "synth/core/clock.h"
#include "synth/core/format_error.h"
#include "synth/io/workspace.h"
#include "synth/synthesis/synthesis_shard.h"

namespace sppnet::apps {

namespace fs = std::filesystem;
using nlohmann::json;
using synth::Clock;
using synth::seconds_since;

namespace {

constexpr const char* kRealOnly = "real-only";
constexpr const char* kRealSynthetic = "real+synthetic";

// `value` × to / from, rounded (a schedule scaled with its step budget).
uint64_t scaled(uint64_t value, uint64_t from, uint64_t to) {
  return from == 0 ? value : uint64_t((long double)value * to / from + 0.5L);
}

// Sets a train section's budget to `steps` with its schedule (the learning-rate drop and the warm-up, in steps)
// scaled alike, so that the same schedule runs whole in another budget.
void set_steps(json& train, uint64_t steps) {
  const uint64_t old = train.value("steps", uint64_t(0));
  if (old) {
    if (train.contains("lr-step-steps"))
      train["lr-step-steps"] = std::max<uint64_t>(1, scaled(train["lr-step-steps"].get<uint64_t>(), old, steps));
    if (train.contains("warmup-steps")) train["warmup-steps"] = scaled(train["warmup-steps"].get<uint64_t>(), old, steps);
  }
  train["steps"] = steps;
}

// A budget in epochs as the same budget in steps (`batches` a epoch), the drop in steps too, so that it can be scaled.
void epochs_to_steps(json& train, uint64_t batches) {
  if (!train.contains("epochs") || train.contains("steps")) return;
  train["steps"] = train["epochs"].get<uint64_t>() * batches;
  train.erase("epochs");
  if (train.contains("lr-step") && !train.contains("lr-step-steps")) {
    train["lr-step-steps"] = std::max<uint64_t>(1, train["lr-step"].get<uint64_t>() * batches);
    train.erase("lr-step");
  }
}

// The train section of one model: the recipe's, with the real-only changes for that model. A real-only budget of
// its own without a schedule of its own takes the train section's schedule scaled to it (the drop at the same
// share of the steps, the warm-up too).
json model_section(const Recipe& r, bool synthetic) {
  json t = r.train;
  if (synthetic) return t;
  json real = r.real_only;
  if (real.contains("steps") && t.contains("steps")) {
    json scaled_train = t;
    set_steps(scaled_train, real["steps"].get<uint64_t>());
    for (const char* key : {"lr-step-steps", "warmup-steps"})
      if (!real.contains(key) && scaled_train.contains(key)) real[key] = scaled_train[key];
  }
  t.update(real_only_training_fields(real));
  return t;
}

std::string model_path(const std::string& ws, const char* name, uint64_t seed, uint64_t first_seed) {
  const std::string stem = seed == first_seed ? name : std::string(name) + "-seed-" + std::to_string(seed);
  return (fs::path(ws) / "models" / (stem + ".sppc")).string();
}

TrainRequest train_request(const Recipe& r, const std::string& ws, const std::string& model, bool synthetic,
                           uint64_t seed) {
  TrainRequest t;
  apply_recipe_section(model_section(r, synthetic), r.origin, synthetic ? "train" : "real-only",
                       [&](CLI::App& c) { bind_train_options(c, t); });
  t.workspace = ws;
  t.model = model;
  t.synthetic = synthetic;
  t.seed = seed;
  return t;
}

// What a fit's model file records: the recipe (whole, so that the file says how it was made), which of its models
// the file is, and the training seed.
json model_record(const Recipe& r, bool synthetic, uint64_t seed) {
  return {{"recipe", r.json()}, {"model", synthetic ? kRealSynthetic : kRealOnly}, {"training_seed", seed}};
}

// Whether the model file at `model` continues as `record` asks: the same model and seed, trained on views made
// alike (the synth section) with the same settings (this model's train section; the other model's may differ).
// A file of another record (an earlier recipe, a killed run of another fit) is trained anew.
bool resumable(const std::string& model, const json& record, bool synthetic) {
  std::error_code ec;
  if (!fs::exists(model, ec)) return false;
  try {
    const net::Checkpoint c = net::read_checkpoint(model);
    if (c.recipe.empty()) return false;
    const json stored = json::parse(c.recipe);
    const Recipe was = parse_recipe(stored.at("recipe"), model);
    const Recipe now = parse_recipe(record.at("recipe"), model);
    return stored.at("model") == record.at("model") && stored.at("training_seed") == record.at("training_seed") &&
           was.synth == now.synth && model_section(was, synthetic) == model_section(now, synthetic);
  } catch (const std::exception&) {
    return false;  // damaged, of an older format or of another verb's record: trained anew
  }
}

uint64_t steps_of(const json& train) { return train.value("steps", uint64_t(0)); }

// Whether WS/synth.views is the store the recipe's synthesis makes: scene.json records the settings it was made
// with (apps/synth.cpp), and the store is there.
bool synthesis_current(const std::string& ws_dir, const synth::Workspace& ws, const SynthRequest& s) {
  std::error_code ec;
  if (!fs::exists(fs::path(ws_dir) / synth::kSynthViewsFile, ec) || ws.scene.synthesis.empty()) return false;
  const json record = json::parse(ws.scene.synthesis);
  return record.value("settings", std::string()) ==
         synth::synthesis_settings_text(effective_synthesis_options(s, ws));
}

void stage(const FitRequest& f, int k, int total, const std::string& what) {
  std::printf("\n[%d/%d] %s\n", f.first_stage + k, f.stages ? f.stages : total, what.c_str());
  std::fflush(stdout);
}

// Seconds per step of the real+synthetic model, over a few steps trained into a scratch file and removed.
double time_steps(const Recipe& r, const std::string& ws, uint64_t seed) {
  const std::string scratch = (fs::path(ws) / "models" / ".fit-timing.sppc").string();
  TrainRequest t = train_request(r, ws, scratch, true, seed);
  t.steps = 8;
  t.epochs = 0;
  t.minutes = 0;
  t.checkpoint_seconds = 1e9;
  t.out = nullptr;
  const TrainSummary s = run_train(t);
  for (const std::string& f : {scratch, s.log_csv, s.loss_svg, scratch + ".lock"}) fs::remove(f);
  return s.seconds / double(std::max(1u, s.last_step - s.first_step));
}

// Sets the recipe's step budgets so that both models' whole schedules fit `f.minutes` less what has run
// (`elapsed` seconds) and a fifth kept for the evaluation, at the step time a few timed steps give here. A budget
// in epochs becomes one in steps first; the real-only model keeps its share of the other's steps.
void fit_budget_to_minutes(Recipe& recipe, const FitRequest& f, uint64_t real_views, uint64_t synthetic_views,
                           uint64_t seed, double elapsed) {
  const auto batches = [&](bool synthetic) {
    const json t = model_section(recipe, synthetic);
    const uint64_t views = std::max<uint64_t>(1, real_views + (synthetic ? synthetic_views : 0));
    return std::max<uint64_t>(1, views / std::clamp<uint64_t>(t.value("batch", uint64_t(300)), 1, views));
  };
  epochs_to_steps(recipe.train, batches(true));
  json real = model_section(recipe, false);
  epochs_to_steps(real, batches(false));
  const double per_step = time_steps(recipe, f.workspace, seed);
  const double ratio =
      f.compare ? double(steps_of(real)) / double(std::max<uint64_t>(1, steps_of(recipe.train))) : 0.0;
  const double left = 0.8 * f.minutes * 60 - elapsed;
  const uint64_t steps = uint64_t(std::max(0.0, left / (per_step * f.training_seeds * (1 + ratio))));
  if (steps < 10) {
    char b[160];
    std::snprintf(b, sizeof b, "fit: %g minutes leave time for %llu steps of %.1f ms here; give more --minutes",
                  f.minutes, (unsigned long long)steps, 1e3 * per_step);
    throw std::invalid_argument(b);
  }
  set_steps(recipe.train, steps);
  if (f.compare) {
    set_steps(real, std::max<uint64_t>(1, uint64_t(std::llround(ratio * double(steps)))));
    // model_section() holds the training fields only; the real-only model's input stays in its section.
    if (recipe.real_only.contains(kRealOnlyInputField))
      real[kRealOnlyInputField] = recipe.real_only[kRealOnlyInputField];
    recipe.real_only = real;  // whole: the real-only model's section now says everything it changes
  }
  std::printf("budget: %g minutes; a step takes %.1f ms here, so %llu steps of the real+synthetic model%s\n", f.minutes,
              1e3 * per_step, (unsigned long long)steps,
              f.compare ? (" and " + std::to_string(steps_of(real)) + " of the real-only one").c_str() : "");
}

}  // namespace

json run_fit(const FitRequest& f) {
  const auto t0 = Clock::now();
  if (f.training_seeds < 1 || f.training_seeds > 100)
    throw std::invalid_argument("fit: expected 1 to 100 training seeds, found " + std::to_string(f.training_seeds));
  if (f.training_seeds > 1 && !f.compare) throw std::invalid_argument("fit: --training-seeds needs --compare");
  if (!std::isfinite(f.minutes) || f.minutes < 0)
    throw std::invalid_argument("fit: expected --minutes of 0 (the recipe's steps) or more");
  synth::Workspace ws = synth::read_workspace(f.workspace);
  const rt::DeviceInfo device = rt::Context().info();

  // The recipe: the one asked for, or the device's.
  RecipeChoice choice{f.recipe, "asked for"};
  if (f.recipe.empty()) choice = default_recipe_for_device(device.is_cpu(), device.name);
  Recipe recipe = load_recipe(choice.name).for_scene(ws.scene.kind);  // what fit.json records: resolved
  std::printf("recipe: %s (%s): %s\n", recipe.name.c_str(), choice.why.c_str(), recipe.when.c_str());
  if (f.seed) recipe.synth["seed"] = recipe.train["seed"] = f.seed;
  // Each model's budget on its own: the real-only model keeps its schedule when the other's steps change.
  json pinned = model_section(recipe, false);
  if (f.steps) set_steps(pinned, f.steps);
  if (f.synthetic_steps) set_steps(recipe.train, f.synthetic_steps);
  for (const char* key : {"steps", "lr-step-steps", "warmup-steps"})
    if (pinned.contains(key) && (f.steps || f.synthetic_steps)) recipe.real_only[key] = pinned[key];
  const uint64_t first_seed = recipe.train.value("seed", uint64_t(1));
  const fs::path reports = f.reports.empty() ? fs::path(f.workspace) / "reports" : fs::path(f.reports);
  const int stages = f.compare ? 4 : 3;

  // 1. The synthetic views, unless the store is the one this recipe makes.
  stage(f, 0, stages, "synthesising views from the map (paper §4, with occlusion)");
  SynthRequest sr;
  sr.workspace = f.workspace;
  apply_recipe_section(recipe.synth, recipe.origin, "synth", [&](CLI::App& c) { bind_synth_options(c, sr); });
  sr.recipe = recipe.json();
  sr.options_used = recipe.synth;
  const bool synthesise = !synthesis_current(f.workspace, ws, sr);
  synth::SynthesisSummary synthesised;
  if (synthesise) {
    synthesised = run_synth(sr);
    ws = synth::read_workspace(f.workspace);
  } else {
    std::printf("kept %s: scene.json records it was made with these settings\n",
                (fs::path(f.workspace) / synth::kSynthViewsFile).c_str());
  }
  const json synthesis = json::parse(ws.scene.synthesis);
  const uint64_t synthetic_views = synthesis.value("views", uint64_t(0));

  // The step budgets: the recipe's, or fitted to the minutes left (a few steps timed first).
  const uint64_t real_views = ws.map.views.size();
  if (f.minutes > 0) fit_budget_to_minutes(recipe, f, real_views, synthetic_views, first_seed, seconds_since(t0));
  if (f.compare) {
    std::printf("budget: %s of the real-only model and %s of the real+synthetic one\n",
                steps_of(model_section(recipe, false))
                    ? (std::to_string(steps_of(model_section(recipe, false))) + " steps").c_str()
                    : "the recipe's epochs",
                steps_of(recipe.train) ? std::to_string(steps_of(recipe.train)).c_str() : "the recipe's epochs");
  }

  // The recipe as this run uses it, before any model trains: a killed run (whose budget --minutes chose) resumes
  // with --recipe on this file.
  fs::create_directories(reports);
  const std::string recipe_path = (reports / "fit-recipe.json").string();
  write_text_atomically(recipe_path, recipe.json().dump(2) + "\n");
  std::printf("recipe as used: %s (if this run is killed, `sppnet fit %s --recipe %s%s` resumes it)\n",
              recipe_path.c_str(), f.workspace.c_str(), recipe_path.c_str(), f.compare ? " --compare" : "");

  // 2. The models: the real-only ones (with --compare), then the real+synthetic ones.
  std::vector<uint64_t> training_seeds;
  for (uint32_t k = 0; k < f.training_seeds; ++k) training_seeds.push_back(first_seed + k);
  json models = json::object();
  double train_seconds[2] = {0, 0};
  std::vector<TrainSummary> firsts(2);
  const auto train_all = [&](bool synthetic) {
    const char* name = synthetic ? kRealSynthetic : kRealOnly;
    for (const uint64_t seed : training_seeds) {
      if (training_seeds.size() > 1) std::printf("-- training seed %llu\n", (unsigned long long)seed);
      const std::string path = model_path(f.workspace, name, seed, first_seed);
      TrainRequest t = train_request(recipe, f.workspace, path, synthetic, seed);
      t.recipe = model_record(recipe, synthetic, seed);
      t.resume = !synthesise && resumable(path, t.recipe, synthetic);
      if (t.resume) std::printf("resuming %s (it was trained with these settings)\n", path.c_str());
      const TrainSummary s = run_train(t);
      train_seconds[synthetic] += s.seconds;
      if (seed == first_seed) {
        firsts[synthetic] = s;
        models[name] = {{"path", path},
                        {"steps", s.last_step},
                        {"epochs", s.epochs},
                        {"lr_step_steps", t.lr_step_steps},
                        {"warmup_steps", t.warmup_steps},
                        {"seconds", s.seconds},
                        {"loss", s.loss},
                        {"views", s.real_views + s.synthetic_views},
                        {"resumed", t.resume}};
        if (synthetic) models[name]["synthetic_nearest_camera_m"] = s.synthetic_nearest_m;
      }
    }
  };
  if (f.compare) {
    stage(f, 1, stages, "training on the real views only");
    // What the real-only model is, so that a reader knows which baseline the comparison is against.
    std::string changes;
    for (const auto& [key, value] : recipe.real_only.items()) changes += (changes.empty() ? "" : ", ") + key + " " + value.dump();
    std::printf("real-only model: the recipe's training settings%s\n",
                changes.empty() ? "" : (" with " + changes + " (its real-only section)").c_str());
    train_all(false);
  }
  stage(f, f.compare ? 2 : 1, stages, "training on the real and the synthetic views");
  train_all(true);

  // 3. The evaluation on the test views, beside PnP, and with --compare where each model's error comes from.
  stage(f, stages - 1, stages,
        f.compare ? "evaluating both on the test views, next to the PnP baseline (and on their training images)"
                  : "evaluating on the test views, next to the PnP baseline");
  const auto t_eval = Clock::now();
  json doc = {{"recipe", recipe.json()},
              {"recipe_choice", choice.why},
              {"workspace", f.workspace},
              {"device", device.name},
              {"counts", {{"train_views", real_views}, {"test_views", ws.test.size()}, {"map_points", ws.map.points.size()},
                          {"synthetic_views", synthetic_views}}},
              {"synthesis", synthesis},
              {"models", models},
              {"evaluation", nullptr}};
  doc["synthesis"]["ran"] = synthesise;
  EvalRequest e;
  apply_recipe_section(recipe.eval, recipe.origin, "eval", [&](CLI::App& c) { bind_eval_options(c, e); });
  e.workspace = f.workspace;
  e.models = {model_path(f.workspace, kRealSynthetic, first_seed, first_seed)};
  if (f.compare) {
    e.models.insert(e.models.begin(), model_path(f.workspace, kRealOnly, first_seed, first_seed));
    // The real-only model in its own input where the recipe names one (its strongest setting), the other in the
    // eval section's. Map-matched input needs the map's descriptors; a map without them keeps all keypoints.
    std::string real_input = recipe.real_only.value(kRealOnlyInputField, e.keypoints);
    if (real_input == kKeypointsMapMatched && !map_has_descriptors(ws.map)) {
      std::printf("real-only model: all keypoints (the recipe's map-matched input needs the map's descriptors, and "
                  "%s's map has none)\n", f.workspace.c_str());
      real_input = "all";
    }
    e.keypoints = real_input + "," + e.keypoints;
  }
  e.csv = (reports / "eval.csv").string();
  e.share = make_eval_share();  // the passes below index the map and match each view set once
  if (ws.test.empty()) {
    std::printf("no test views in %s: nothing to evaluate (an import of a dataset with test frames gives them)\n",
                f.workspace.c_str());
  } else {
    doc["evaluation"] = run_eval(e);
    write_text_atomically((reports / "table.md").string(), eval_table_markdown(doc["evaluation"]));
    if (f.compare) {
      const json& er = doc["evaluation"]["models"][0];
      const json& es = doc["evaluation"]["models"][1];
      const json single = quiet_eval(e, "test", 1, reports / "eval_single.csv");
      const double dm = reduction(er, es, "median_m"), dd = reduction(er, es, "median_deg");
      const double dm1 = reduction(single["models"][0], single["models"][1], "median_m");
      const double dd1 = reduction(single["models"][0], single["models"][1], "median_deg");
      const auto number_or_null = [](double x) { return std::isfinite(x) ? json(x) : json(); };
      doc["median_position_reduction"] = number_or_null(dm);
      doc["median_rotation_reduction"] = number_or_null(dd);
      doc["single_encoding"] = {{"real", pair_medians(single)["real"]},
                                {"synthetic", pair_medians(single)["synthetic"]},
                                {"median_position_reduction", number_or_null(dm1)},
                                {"median_rotation_reduction", number_or_null(dd1)}};
      doc["diagnosis"] = diagnose(e, e.encodings, reports, doc["evaluation"], map_has_descriptors(ws.map));
      const SeedComparison seeds = compare_seeds(
          e, training_seeds,
          [&](const char* name, uint64_t t) {
            return model_path(f.workspace, std::string(name) == "real" ? kRealOnly : kRealSynthetic, t, first_seed);
          },
          e.encodings, reports, doc["evaluation"]);
      doc["training_seeds"] = seeds.json();
      doc["realism"] = doc["diagnosis"]["realism"];
      print_diagnosis(doc["diagnosis"]);
      std::printf("\nreal+synthetic against real-only on the test views: median position error %+.0f %%, median "
                  "rotation error %+.0f %% (each pose averaged over %u keypoint choices per cell; with the paper's "
                  "single choice: %+.0f %%, %+.0f %%)\n",
                  -100 * dm, -100 * dd, e.encodings, -100 * dm1, -100 * dd1);  // reduction() is finite or NaN
      if (training_seeds.size() > 1) print_seed_comparison(seeds);
    } else {
      doc["realism"] = quiet_eval(e, kViewsSyntheticTest, e.encodings, reports / "eval_synthetic-test.csv")["realism"];
    }
    std::printf("\n");
    for (const std::string& line : realism_summary_lines(doc["realism"])) std::printf("%s\n", line.c_str());
  }
  doc["seconds"] = {{"synth", synthesise ? synthesised.seconds : 0.0},
                    {"train_real", train_seconds[0]},
                    {"train_synthetic", train_seconds[1]},
                    {"evaluate", seconds_since(t_eval)},
                    {"total", seconds_since(t0)}};
  const std::string json_path = (reports / "fit.json").string();
  write_text_atomically(json_path, doc.dump(2) + "\n");
  std::printf("training curves: %s%s%s\n", f.compare ? (firsts[0].loss_svg + ", ").c_str() : "",
              firsts[1].loss_svg.c_str(), doc["evaluation"].is_null() ? "" : ("\nerror CDFs: " +
              doc["evaluation"].value("svg", std::string())).c_str());
  std::printf("report: %s (rerun with --recipe %s)\n", json_path.c_str(), json_path.c_str());
  return doc;
}

void add_fit_command(CLI::App& app) {
  auto* f = new FitRequest;  // lives as long as the App (the process)
  CLI::App* cmd = app.add_subcommand(
      "fit", "the whole job on a workspace: synthetic views, training, evaluation beside PnP, reports");
  cmd->add_option("workspace", f->workspace, "the workspace folder (from `sppnet import` or `sppnet map`)")->required();
  add_recipe_option(*cmd, f->recipe)->description(
      "settings: a built-in recipe (cpu, paper, tiny; `sppnet recipe list`) or a recipe file, a fit.json "
      "included (default: cpu on a CPU device, paper on a GPU)");
  cmd->add_option("--minutes", f->minutes, "fit the step budgets to this wall clock (a few steps are timed first)")
      ->check(CLI::Range(0.1, 1e6));
  cmd->add_flag("--compare", f->compare, "also train the real-only model and report where each one's error comes from");
  cmd->add_option("--seed", f->seed, "seed of the synthesis and the training, over the recipe's")
      ->check(CLI::Range(uint64_t(1), uint64_t(1) << 62));
  cmd->add_option("--training-seeds", f->training_seeds,
                  "with --compare: N pairs of models from training seed --seed up, reported as the mean of their "
                  "medians too")
      ->check(CLI::Range(1, 100));
  cmd->callback(as_bad_input<synth::FormatError, net::CheckpointError, net::DivergedError>([f] { run_fit(*f); }));
}

}  // namespace sppnet::apps
