#include "apps/scene_render.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "apps/bad_input.h"
#include "apps/cli_common.h"
#include "apps/workspace/stale_files.h"
#include "synth/core/format_error.h"
#include "synth/render/presets.h"
#include "synth/render/render_scene.h"
#include "synth/render/scene_description.h"

namespace sppnet::apps {

namespace {

synth::render::SceneDescription load_description(const RenderOptions& o) {
  if (o.scene_file.empty()) return synth::render::load_preset(o.preset);
  std::ifstream in(o.scene_file, std::ios::binary);
  if (!in) throw synth::FormatError::whole_file(o.scene_file, "a readable scene description", "no such file");
  std::stringstream text;
  text << in.rdbuf();
  return synth::render::parse_scene_description(text.str(), o.scene_file);
}

std::string shown(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void override_test_path(const RenderOptions& o, synth::render::SceneDescription& scene) {
  if (!std::isnan(o.test_offset)) {
    const double limit = synth::render::max_test_offset(scene.train_path);
    if (!(o.test_offset >= 0 && o.test_offset < limit)) {
      throw std::invalid_argument("--test-offset " + shown(o.test_offset) + ": " + scene.source +
                                  " takes an offset in [0, " + shown(limit) +
                                  ") m (0.9·b²/a, the training ellipse's tightest curvature)");
    }
    scene.test_path.offset = o.test_offset;
  }
  if (!std::isnan(o.test_turn_deg)) {
    if (!(std::abs(o.test_turn_deg) <= 180)) {
      throw std::invalid_argument("--test-turn " + shown(o.test_turn_deg) + ": expected degrees in [-180, 180]");
    }
    scene.test_path.turn_deg = o.test_turn_deg;
  }
}

}  // namespace

RenderSummary render_scene(const RenderOptions& o) {
  if (o.output.empty()) throw std::invalid_argument("no output folder given: sppnet scene render --preset NAME -o DIR");
  if (o.train < 0 || o.test < 0) throw std::invalid_argument("--train and --test take positive frame counts");
  synth::render::SceneDescription scene = load_description(o);
  override_test_path(o, scene);
  // A killed render leaves DIR.tmp-PID (hundreds of images) behind; clear those of dead processes.
  {
    std::error_code ec;
    const std::filesystem::path target = std::filesystem::absolute(o.output, ec).lexically_normal();
    const std::filesystem::path dir = target.filename().empty() ? target.parent_path() : target;
    if (!ec && dir.has_parent_path()) remove_stale_leftovers(dir.parent_path().string(), dir.filename().string());
  }
  synth::render::RenderSettings s;
  s.preset = o.scene_file.empty() ? o.preset : scene.name;
  s.train_frames = o.train;
  s.test_frames = o.test;
  s.width = o.width;
  s.height = o.height;
  s.seed = o.seed;
  s.threads = o.threads;
  const int n_train = o.train > 0 ? o.train : scene.train_path.frames;
  const int n_test = o.test > 0 ? o.test : scene.test_path.frames;
  if (!o.quiet) {
    std::printf("scene render: %s (%s) → %s: %d train + %d test frames, %d×%d, seed %llu; the test path %g m "
                "inside the training path, turned %g°\n",
                scene.name.c_str(), scene.outdoor ? "outdoor" : "indoor", o.output.c_str(), n_train, n_test, o.width,
                o.height, (unsigned long long)o.seed, scene.test_path.offset, scene.test_path.turn_deg);
    std::fflush(stdout);
  }
  const synth::render::FrameProgress progress = [&](const std::string& split, int done, int total) {
    if (o.quiet || (done % 10 != 0 && done != total)) return;
    std::printf("  %s %d/%d\n", split.c_str(), done, total);
    std::fflush(stdout);
  };
  const synth::render::RenderReport r = synth::render::render_dataset(scene, s, o.output, progress);

  RenderSummary out;
  out.output = r.output;
  out.kind = scene.outdoor ? "outdoor" : "indoor";
  out.train = r.train;
  out.test = r.test;
  out.seconds = r.total_seconds;
  out.texture_seconds = r.texture_seconds;
  out.seconds_per_frame = r.render_seconds / std::max(1, r.train + r.test);
  out.cpu_seconds_per_frame = r.cpu_seconds / std::max(1, r.train + r.test);
  if (!o.quiet) {
    std::printf("rendered %d train + %d test frames into %s in %.1f s (textures %.1f s; %.3f s per frame, "
                "%.3f s of CPU; largest sky share %.0f%%)\n",
                out.train, out.test, out.output.c_str(), out.seconds, out.texture_seconds, out.seconds_per_frame,
                out.cpu_seconds_per_frame, 100 * r.max_sky_fraction);
    std::printf("images: %s/images/{train,test}, COLMAP model: %s/sparse, lists: %s/dataset_{train,test}.txt\n",
                out.output.c_str(), out.output.c_str(), out.output.c_str());
  }
  return out;
}

void add_scene_command(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "demo places rendered with known poses");
  scene->require_subcommand(1);
  auto* o = new RenderOptions;  // lives as long as the App (the process)
  CLI::App* cmd = scene->add_subcommand(
      "render", "render a demo place: training and off-path test frames, COLMAP model and pose lists");
  std::string presets;
  for (const std::string& p : synth::render::preset_names()) presets += (presets.empty() ? "" : "|") + p;
  cmd->add_option("--preset", o->preset, "the place: " + presets)->capture_default_str();
  cmd->add_option("--scene", o->scene_file, "a scene description JSON of one's own instead of a preset");
  cmd->add_option("-o,--output", o->output, "the folder to write (refused if it holds anything but a render)")
      ->required();
  cmd->add_option("--train", o->train, "training frames (default: the place's)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--test", o->test, "test frames (default: the place's)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--test-offset", o->test_offset,
                  "metres the test path lies inside the training path (default: the place's); with --test-turn, "
                  "a validation route to choose settings on, apart from the test path");
  cmd->add_option("--test-turn", o->test_turn_deg, "degrees the test path's cameras turn in yaw (default: the place's)");
  cmd->add_option("--image-width", o->width, "image width in pixels")->capture_default_str()->check(CLI::Range(8, 8192));
  cmd->add_option("--image-height", o->height, "image height in pixels")->capture_default_str()->check(CLI::Range(8, 8192));
  // Before 2026-12-23 these were --width and --height, which train's --width (a parameter multiplier) shares.
  add_renamed_option(*cmd, "--width", "--image-width", "pixels; train's --width is the network's parameter multiplier");
  add_renamed_option(*cmd, "--height", "--image-height", "pixels");
  cmd->add_option("--seed", o->seed, "textures and path jitter")->capture_default_str();
  cmd->add_option("--threads", o->threads, "threads (0: every core)")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->callback(as_bad_input<synth::FormatError>([o] { render_scene(*o); }));
}

}  // namespace sppnet::apps
