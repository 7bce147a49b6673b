#include "apps/synth.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "apps/bad_input.h"
#include "apps/cli_common.h"
#include "apps/recipe/recipe.h"
#include "apps/report/progress_bar.h"
#include "apps/workspace/run_lock.h"
#include "apps/workspace/stale_files.h"
#include "net/distributed/communicator.h"
#include "net/distributed/rank_agreement.h"
#include "synth/core/format_error.h"
#include "synth/synthesis/realism.h"
#include "synth/synthesis/scale_window.h"
#include "synth/synthesis/synthesis_shard.h"
#include "synth/synthesis/synthetic_store.h"
#include "synth/io/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

// "I/N" → (I, N), refused unless both are whole numbers (no sign) and 0 <= I < N < 2^32.
std::pair<uint32_t, uint32_t> parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  auto number = [&](const std::string& part, uint64_t& out) {
    if (part.empty() || part.size() > 10 || part.find_first_not_of("0123456789") != std::string::npos) return false;
    out = std::stoull(part);
    return out <= UINT32_MAX;
  };
  uint64_t i = 0, n = 0;
  if (slash == std::string::npos || !number(text.substr(0, slash), i) || !number(text.substr(slash + 1), n) ||
      n == 0 || i >= n)
    throw std::invalid_argument("synth: expected --shard I/N with 0 <= I < N, found '" + text + "'");
  return {uint32_t(i), uint32_t(n)};
}

void print_summary(const synth::SynthesisSummary& s, const std::string& path) {
  const double per_view = s.kept ? double(s.projected + s.outliers + s.homography + s.uncovered) / double(s.kept) : 0.0;
  std::printf("candidates: %llu\nremoved as repeats: %llu\nremoved near the cloud: %llu\nremoved inside a "
              "structure: %llu\nremoved for spread: %llu\nsynthetic views: %llu\nkeypoints per view: %.1f "
              "(projected %.1f, outliers %.1f, homography %.1f, uncovered %.1f)\noccluded points: %llu\ntime: %.1f s (%.0f "
              "candidates/s)\nwritten: %s\n",
              (unsigned long long)s.candidates, (unsigned long long)s.removed_duplicate,
              (unsigned long long)s.removed_near_cloud, (unsigned long long)s.removed_inside,
              (unsigned long long)s.removed_spread, (unsigned long long)s.kept, per_view,
              s.kept ? double(s.projected) / s.kept : 0.0, s.kept ? double(s.outliers) / s.kept : 0.0,
              s.kept ? double(s.homography) / s.kept : 0.0, s.kept ? double(s.uncovered) / s.kept : 0.0,
              (unsigned long long)s.occluded, s.seconds,
              s.seconds > 0 ? double(s.candidates) / s.seconds : 0.0, path.c_str());
}

// The workspace's shard files (synthesis_shard_file names): those of `count` shards, or every one when 0.
std::vector<fs::path> shard_files(const std::string& workspace, uint32_t count) {
  std::vector<fs::path> files;
  if (count) {
    for (uint32_t i = 0; i < count; ++i) files.push_back(fs::path(workspace) / synth::synthesis_shard_file(i, count));
    return files;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(workspace)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("synth-shard-") && name.ends_with(".views")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// An empty store would replace a good one with nothing to train on: keep what is there and say why.
void refuse_no_views(const std::string& workspace, std::size_t views, uint64_t candidates, const std::string& path) {
  if (views > 0) return;
  const std::string kept = fs::exists(path) ? path + " is kept as it was" : "nothing is written";
  throw std::invalid_argument(workspace + ": expected at least one synthetic view, found none of " +
                              std::to_string(candidates) + " candidates (every one pruned); " + kept);
}

// Merges the shard files (of `count` shards, or all there are) into synth.views and the summary into scene.json,
// then removes the shard files.
synth::SynthesisSummary merge_shards(const std::string& workspace, synth::Workspace& ws, bool quiet,
                                     uint32_t count = 0) {
  std::vector<synth::SynthesisShard> shards;
  const std::vector<fs::path> files = shard_files(workspace, count);
  for (const fs::path& f : files) shards.push_back(synth::read_synthesis_shard(f.string(), ws.map));
  synth::SynthesisSummary s;
  const auto views = synth::merge_synthesis_shards(std::move(shards), workspace, &s);
  const std::string path = (fs::path(workspace) / synth::kSynthViewsFile).string();
  refuse_no_views(workspace, views.size(), s.candidates, path);
  synth::write_synthetic_views(path, ws.map, views);
  ws.scene.synthesis = s.json();  // the shards' settings agree (read_synthesis_shard), but no shard holds them whole
  synth::write_scene_info(workspace, ws);
  for (const fs::path& f : files) fs::remove(f);
  if (!quiet) {
    std::printf("merged %zu shards\n", files.size());
    print_summary(s, path);
  }
  return s;
}

// What scene.json records as "synthesis": the summary, the options as used and their settings text (so that `fit`
// can tell whether the store is the one a recipe asks for), and the recipe as used.
std::string synthesis_record(const synth::SynthesisSummary& s, const synth::SynthesisOptions& o,
                             const nlohmann::json& recipe, const nlohmann::json& options_used) {
  nlohmann::json j = nlohmann::json::parse(s.json());
  j["options"] = options_used;
  j["settings"] = synth::synthesis_settings_text(o);
  j["scale_window_px"] = {o.selection.min_scale_px, o.selection.max_scale_px};  // neither shards nor threads change the views
  if (!recipe.is_null()) j["recipe"] = recipe;
  return j.dump();
}

// The workspace's synthesis lock, then the leftovers of killed syntheses removed (synth.views.tmp-PID, tens of
// megabytes, or scene.json.tmp-PID): what every run that writes synth.views does first.
void lock_for_writing(std::optional<SynthesisLock>& lock, const std::string& workspace, bool quiet) {
  lock.emplace(workspace);
  for (const std::string& stale : remove_stale_leftovers(workspace))
    if (!quiet) std::printf("removed a killed run's leftover: %s\n", stale.c_str());
}

}  // namespace

synth::SynthesisOptions effective_synthesis_options(const SynthRequest& r, const synth::Workspace& ws) {
  synth::SynthesisOptions o = r.options;
  const synth::SynthesisOptions scene = synth::synthesis_options_for(ws.scene.kind == synth::SceneKind::outdoor,
                                                                     ws.scene.metres_per_unit);
  o.augmentation.outdoor = scene.augmentation.outdoor || r.indoor_ground_turns;
  if (r.indoor_no_outliers && ws.scene.kind == synth::SceneKind::indoor) o.realism.outliers = false;
  o.augmentation.shift_m = r.shift_m >= 0 ? r.shift_m : scene.augmentation.shift_m;
  o.metres_per_unit = scene.metres_per_unit;
  if (r.scale_window == "detector") {
    const auto window = synth::detector_scale_window(ws.map);
    if (!window) {
      throw std::invalid_argument(r.workspace + ": expected training keypoints with SIFT scales for --scale-window "
                                  "detector, found none (an import without SIFT; use --scale-window paper)");
    }
    o.selection.min_scale_px = window->first;
    o.selection.max_scale_px = window->second;
  }
  return o;
}

synth::SynthesisOptions recorded_synthesis_options(const synth::Workspace& ws, std::string* how) {
  SynthRequest r;
  const nlohmann::json record = ws.scene.synthesis.empty() ? nlohmann::json::object()
                                                            : nlohmann::json::parse(ws.scene.synthesis);
  if (record.contains("options") && record["options"].is_object()) {
    apply_recipe_section(record["options"], "scene.json's synthesis record", "synth",
                         [&](CLI::App& c) { bind_synth_options(c, r); });
    if (how) *how = "the options synth.views was made with";
  } else if (how) {
    *how = "synth's defaults: scene.json records no options";
  }
  return effective_synthesis_options(r, ws);
}

synth::SynthesisSummary run_synth(SynthRequest r) {
  net::distributed::Communicator& ranks = net::distributed::world();
  if (r.merge) {
    if (!r.shard.empty()) throw std::invalid_argument("synth: --merge and --shard exclude each other");
    // A merge is one writer's work: under mpirun rank 0 alone merges, the others wait for it.
    synth::SynthesisSummary s;
    if (ranks.rank() == 0) {
      synth::Workspace ws = synth::read_workspace(r.workspace);
      std::optional<SynthesisLock> lock;
      lock_for_writing(lock, r.workspace, r.quiet);
      s = merge_shards(r.workspace, ws, r.quiet);
    }
    ranks.barrier();
    return s;
  }
  // Under mpirun every rank makes its shard; rank 0 merges them and alone prints.
  const bool ranked = r.shard.empty() && ranks.size() > 1;
  const auto [shard, shards] = ranked ? std::pair<uint32_t, uint32_t>(uint32_t(ranks.rank()), uint32_t(ranks.size()))
                               : r.shard.empty() ? std::pair<uint32_t, uint32_t>(0, 1)
                                                 : parse_shard(r.shard);
  if (ranked && ranks.rank() != 0) r.quiet = true;
  synth::Workspace ws = synth::read_workspace(r.workspace);
  // One writer of synth.views and scene.json at a time; shards of one run (--shard) write files of their own.
  std::optional<SynthesisLock> lock;
  if (shards == 1 || (ranked && ranks.rank() == 0)) lock_for_writing(lock, r.workspace, r.quiet);
  synth::SynthesisOptions& o = r.options;
  o = effective_synthesis_options(r, ws);
  o.shard = shard, o.shards = shards;
  // The ranks of one mpirun make shards of one run: other settings on a rank would make a merge of two runs.
  if (ranked) {
    net::distributed::require_same_settings(ranks, "synth",
                                            r.workspace + ": " + synth::synthesis_settings_text(o));
  }
  synth::check_synthesis_input(ws.map);
  const std::string path =
      (fs::path(r.workspace) / (shards > 1 ? synth::synthesis_shard_file(shard, shards) : synth::kSynthViewsFile))
          .string();
  if (!r.quiet) {
    const double outlier_fraction = synth::outlier_fraction_for(o.realism, ws.map);
    std::printf("synthesising from %zu training views and %zu map points: %u candidates per pose, %s ranges "
                "(±%g m, ±%g°), occlusion %s, descriptor noise %s, pixel noise %s, outliers %s (%g per projected point, descriptors of %s)\n",
                ws.map.views.size(), ws.map.points.size(), o.augmentation.per_pose,
                !o.augmentation.outdoor ? "indoor" : r.indoor_ground_turns && ws.scene.kind == synth::SceneKind::indoor
                                                   ? "ground-plane (indoors)" : "outdoor",
                o.augmentation.shift_m, o.augmentation.turn_deg,
                o.occlusion.enabled ? "on" : "off", o.realism.descriptor_noise ? "on" : "off",
                o.realism.pixel_noise ? "on" : "off", o.realism.outliers ? "on" : "off", outlier_fraction,
                o.realism.unmatched_outlier_descriptors ? "unmatched keypoints" : "map points");
    std::printf("scale window: [%.3g, %.3g] px (%s)\n", o.selection.min_scale_px, o.selection.max_scale_px,
                r.scale_window == "detector" ? "the training keypoints' 0.5th to 99.5th percentile of scale"
                                             : "the paper's, set for VisualSFM's SIFT");
    std::printf("projected points' descriptors: %s\n",
                o.selection.random_observation ? "from a random observation that passes the scale and angle criteria"
                                               : "from the nearest observing camera (the paper's)");
    if (o.realism.outliers && o.realism.outlier_fraction_from_training)
      std::printf("outlier fraction from the training images: %.1f %% of their keypoints are in no map point\n",
                  100.0 * 2 * outlier_fraction / (1 + 2 * outlier_fraction));
    if (o.realism.uncovered_grid)
      std::printf("uncovered cells: each cell of a %ux%u grid where no map point projects gets keypoints of %s "
                  "that are in no map point, %s\n", o.realism.uncovered_grid, o.realism.uncovered_grid,
                  o.realism.uncovered_from_source ? "the view's source image" : "any training image",
                  o.realism.uncovered_at_source_keypoints ? "where that image has them in the cell"
                                                          : "at random in the cell");
    if (o.realism.outliers && o.realism.unmatched_through_surfaces)
      std::printf("unmatched keypoints of the source image: each through the plane of its nearest map-point "
                  "keypoints, %s\n", o.realism.unmatched_all ? "every one the view sees" : "as many as the random outliers");
    if (shards > 1) std::printf("shard %u of %u (0-based)%s\n", shard, shards, ranked ? ", one per MPI rank" : "");
    // The synthesizer falls back to the paper's outliers when no training keypoint is left out of the map: say so.
    if (((o.realism.outliers && o.realism.unmatched_outlier_descriptors) || o.realism.uncovered_grid) &&
        synth::keypoint_pool(synth::unmatched_keypoints(ws.map)).empty())
      std::printf("note: every training keypoint is in the map, so the %s copy map points' observations\n",
                  o.realism.uncovered_grid ? "outliers and the uncovered cells' keypoints" : "outliers");
    std::fflush(stdout);
  }
  const bool tty = !r.quiet && ::isatty(STDOUT_FILENO) != 0;
  synth::SynthesisSummary s;
  const auto views = synth::synthesize_views(ws.map, o, &s, [&](uint64_t done, uint64_t total) {
    if (tty) draw_progress_bar(stdout, "synthesising", done, total, "candidates", false);
  });
  if (tty) std::printf("\r\033[K");
  if (shards > 1) {
    synth::write_synthesis_shard(path, ws.map, {shard, shards, o.seed, synth::synthesis_settings_fingerprint(o), s, views});
    if (!r.quiet) std::printf("shard %u/%u: %llu synthetic views of %llu candidates\nwritten: %s\n", shard, shards,
                              (unsigned long long)s.kept, (unsigned long long)s.candidates, path.c_str());
    if (!ranked) return s;
    ranks.barrier();  // every shard written
    if (ranks.rank() == 0) s = merge_shards(r.workspace, ws, r.quiet, shards);
    ranks.barrier();  // synth.views written before any rank reports success
    return s;
  }
  refuse_no_views(r.workspace, views.size(), s.candidates, path);
  synth::write_synthetic_views(path, ws.map, views);
  ws.scene.synthesis = synthesis_record(s, o, r.recipe, r.options_used);
  synth::write_scene_info(r.workspace, ws);
  // Shards of an earlier sharded run (one a killed mpirun left, say) are superseded by this store: a later
  // --merge of them would replace it with an older run's views.
  for (const fs::path& f : shard_files(r.workspace, 0)) {
    std::error_code ec;
    if (fs::remove(f, ec) && !r.quiet) std::printf("removed an earlier sharded run's %s\n", f.filename().c_str());
  }
  if (!r.quiet) print_summary(s, path);
  return s;
}

// A two-valued choice of synth's advanced options: `flag` is whether the value given is `on`, one of `values`
// (listed in the help in that order).
void add_choice(CLI::App& cmd, const char* name, bool& flag, const std::array<const char*, 2>& values, const char* on,
                const char* help) {
  cmd.add_option_function<std::string>(name, [&flag, on](const std::string& v) { flag = v == on; }, help)
      ->check(CLI::IsMember({std::string(values[0]), std::string(values[1])}))
      ->group(kAdvancedOptions);
}

void bind_synth_options(CLI::App& cmd, SynthRequest& r) {
  synth::SynthesisOptions& o = r.options;
  cmd.add_option("--per-pose", o.augmentation.per_pose, "candidate poses per training pose")->check(CLI::Range(1, 100000));
  cmd.add_option("--seed", o.seed, "seed of every random choice");
  const char* advanced = kAdvancedOptions;
  cmd.add_option("--shift", r.shift_m, "shift range in metres (default: outdoor 2.5, indoor 0.25)")
      ->check(CLI::Range(0.0, 1e6))
      ->group(advanced);
  cmd.add_option("--turn", o.augmentation.turn_deg, "turn range in degrees")->check(CLI::Range(0.0, 180.0))->group(advanced);
  add_choice(cmd, "--indoor-turns", r.indoor_ground_turns, {"any", "ground"}, "ground",
             "how an indoor scene's candidates are drawn: any (shifted along every axis, turned about a random axis: "
             "the paper's) or ground (as outdoors: along the plane fitted to the training cameras and about its "
             "normal, so never rolled; the indoor shift range; not in the paper)");
  add_choice(cmd, "--indoor-outliers", r.indoor_no_outliers, {"paper", "none"}, "none",
             "an indoor scene's outliers: paper (random pixels with map descriptors and homography keypoints, 0.25 "
             "per projected point each) or none (outdoor scenes keep them; not in the paper)");
  cmd.add_option("--scale-window", r.scale_window,
                 "which projected points a view keeps by their scale: paper ([1.25, 120] px, VisualSFM's SIFT) or "
                 "detector (the 0.5th to 99.5th percentile of the training keypoints' own scales; not in the paper)")
      ->check(CLI::IsMember({"paper", "detector"}))
      ->group(advanced);
  add_choice(cmd, "--orientation", o.selection.transfer_orientation, {"copy", "transfer"}, "transfer",
             "a projected keypoint's orientation: copy (its observation's, the paper's) or transfer (that orientation "
             "carried through the change of view, so that a rolled view rolls its keypoints; not in the paper)");
  add_choice(cmd, "--descriptor-from", o.selection.random_observation, {"nearest", "random"}, "random",
             "which observation of a projected point gives its descriptor and orientation: nearest (the one whose "
             "camera is nearest the view's, the paper's) or random (any that passes the scale and angle criteria, "
             "drawn per view, so that a view does not carry its source image's own descriptors; not in the paper)");
  cmd.add_flag("--no-occlusion", [&o](int64_t) { o.occlusion.enabled = false; },
               "no occlusion rays or inside test (the paper exactly)")
      ->group(advanced);
  cmd.add_flag("--no-noise", [&o](int64_t) { o.realism.descriptor_noise = o.realism.pixel_noise = false; },
               "no descriptor or pixel noise (the paper's Net′)")
      ->group(advanced);
  cmd.add_flag("--no-outliers", [&o](int64_t) { o.realism.outliers = false; },
               "no random or homography outliers (the paper's Net′°)")
      ->group(advanced);
  cmd.add_option("--fill-uncovered", o.realism.uncovered_grid,
                 "N: each cell of an N×N grid where no map point projects gets keypoints copying training keypoints "
                 "that are in no map point (not in the paper; 0: off)")
      ->check(CLI::Range(0, 256))
      ->group(advanced);
  add_choice(cmd, "--fill-from", o.realism.uncovered_from_source, {"source", "any"}, "source",
             "what --fill-uncovered copies: source (the unmatched keypoints of the view's source image, the "
             "default) or any (of any training image)");
  add_choice(cmd, "--fill-at", o.realism.uncovered_at_source_keypoints, {"random", "source-keypoints"},
             "source-keypoints",
             "where --fill-uncovered puts keypoints: random (anywhere in each uncovered cell, the default) or "
             "source-keypoints (only in the cells where the copied image has unmatched keypoints, at their positions, "
             "so that blank surfaces stay blank)");
  cmd.add_option_function<std::string>(
         "--outlier-fraction",
         [&o](const std::string& v) {
           o.realism.outlier_fraction_from_training = v == "auto";
           if (o.realism.outlier_fraction_from_training) return;
           char* end = nullptr;
           const double f = std::strtod(v.c_str(), &end);
           if (v.empty() || *end != '\0' || !(f >= 0.0 && f <= 10.0))
             throw CLI::ValidationError("--outlier-fraction",
                                        "expected a number in [0, 10] or auto, found '" + v + "'");
           o.realism.outlier_fraction = f;
         },
         "random outliers per projected point, and as many unmatched keypoints moved by a homography: a number "
         "(default 0.25, the paper's) or auto (the training images' share of keypoints in no map point, halved: "
         "not in the paper)")
      ->group(advanced);
  add_choice(cmd, "--unmatched-transfer", o.realism.unmatched_through_surfaces, {"homography", "surface"}, "surface",
             "how the source image's keypoints that are in no map point reach a view: homography (one for the whole "
             "image, the paper's) or surface (each through the plane of its nearest map-point keypoints, with the "
             "projection's scale, angle and occlusion tests; not in the paper)");
  add_choice(cmd, "--unmatched-count", o.realism.unmatched_all, {"outliers", "all"}, "all",
             "with --unmatched-transfer surface: how many: outliers (at most as many as the random outliers, the "
             "paper's count) or all (every one the view sees)");
  add_choice(cmd, "--outlier-descriptors", o.realism.unmatched_outlier_descriptors, {"map", "unmatched"},
             "unmatched",
             "what the random outliers copy: map (a random map point's observation, the paper's) or unmatched (a "
             "random training keypoint that no map point holds, like the features an off-path image sees)");
}

void add_synth_command(CLI::App& app) {
  auto* a = new RequestWithRecipe<SynthRequest>;  // lives as long as the App (the process)
  SynthRequest* r = &a->request;
  CLI::App* cmd = app.add_subcommand("synth", "synthetic training views from the map (paper §4) into WS/synth.views");
  cmd->add_option("workspace", r->workspace, "the workspace folder")->required();
  add_recipe_option(*cmd, a->recipe);
  bind_synth_options(*cmd, *r);
  cmd->add_option("--threads", r->options.threads, "threads (default: every core)")->check(CLI::Range(0, 1024));
  cmd->add_option("--shard", r->shard,
                  "I/N: make only shard I of N into WS/synth-shard-I-of-N.views (then --merge); under mpirun "
                  "each rank makes its own and rank 0 merges");
  cmd->add_flag("--merge", r->merge, "merge the workspace's shard files into synth.views");
  cmd->callback(as_bad_input<synth::FormatError>([a, cmd] {
    SynthRequest& r = a->request;
    r.recipe = apply_verb_recipe(a->recipe, "synth", r.workspace, *cmd,
                                 [&](CLI::App& c) { bind_synth_options(c, r); }, stdout);
    r.options_used = r.recipe.is_null() ? section_as_used(nlohmann::json::object(), *cmd) : r.recipe["synth"];
    run_synth(r);
  }));
}

}  // namespace sppnet::apps
