#include "apps/synth.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "apps/bad_input.h"
#include "synth/format_error.h"
#include "synth/synthesis/synthetic_store.h"
#include "synth/workspace.h"

namespace sppnet::apps {

namespace fs = std::filesystem;

namespace {

void progress_bar(uint64_t done, uint64_t total) {
  constexpr int kWidth = 30;
  const int filled = total ? int(done * kWidth / total) : kWidth;
  std::printf("\rsynthesising [%s%s] %llu/%llu candidates", std::string(size_t(filled), '#').c_str(),
              std::string(size_t(kWidth - filled), ' ').c_str(), (unsigned long long)done, (unsigned long long)total);
  std::fflush(stdout);
}

}  // namespace

synth::SynthesisSummary run_synth(SynthRequest r) {
  synth::Workspace ws = synth::read_workspace(r.workspace);
  synth::SynthesisOptions& o = r.options;
  o.augmentation.outdoor = ws.scene.kind == synth::SceneKind::outdoor;
  o.augmentation.shift_m = r.shift_m >= 0 ? r.shift_m : (o.augmentation.outdoor ? 2.5 : 0.25);
  o.metres_per_unit = ws.scene.metres_per_unit;
  synth::check_synthesis_input(ws.map);
  const std::string path = (fs::path(r.workspace) / synth::kSynthViewsFile).string();
  if (!r.quiet) {
    std::printf("synthesising from %zu training views and %zu map points: %u candidates per pose, %s ranges "
                "(±%g m, ±%g°), occlusion %s, descriptor noise %s, pixel noise %s, outliers %s\n",
                ws.map.views.size(), ws.map.points.size(), o.augmentation.per_pose,
                o.augmentation.outdoor ? "outdoor" : "indoor", o.augmentation.shift_m, o.augmentation.turn_deg,
                o.occlusion.enabled ? "on" : "off", o.realism.descriptor_noise ? "on" : "off",
                o.realism.pixel_noise ? "on" : "off", o.realism.outliers ? "on" : "off");
    std::fflush(stdout);
  }
  const bool tty = !r.quiet && ::isatty(STDOUT_FILENO) != 0;
  synth::SynthesisSummary s;
  const auto views = synth::synthesize_views(ws.map, o, &s, [&](uint64_t done, uint64_t total) {
    if (tty) progress_bar(done, total);
  });
  if (tty) std::printf("\r\033[K");
  synth::write_synthetic_views(path, ws.map, views);
  ws.scene.synthesis = s.json();
  synth::write_scene_info(r.workspace, ws);
  if (!r.quiet) {
    const double per_view = s.kept ? double(s.projected + s.outliers + s.homography) / double(s.kept) : 0.0;
    std::printf("candidates: %llu\nremoved as repeats: %llu\nremoved near the cloud: %llu\nremoved inside a "
                "structure: %llu\nremoved for spread: %llu\nsynthetic views: %llu\nkeypoints per view: %.1f "
                "(projected %.1f, outliers %.1f, homography %.1f)\noccluded points: %llu\ntime: %.1f s (%.0f "
                "candidates/s)\nwritten: %s\n",
                (unsigned long long)s.candidates, (unsigned long long)s.removed_duplicate,
                (unsigned long long)s.removed_near_cloud, (unsigned long long)s.removed_inside,
                (unsigned long long)s.removed_spread, (unsigned long long)s.kept, per_view,
                s.kept ? double(s.projected) / s.kept : 0.0, s.kept ? double(s.outliers) / s.kept : 0.0,
                s.kept ? double(s.homography) / s.kept : 0.0, (unsigned long long)s.occluded, s.seconds,
                s.seconds > 0 ? double(s.candidates) / s.seconds : 0.0, path.c_str());
  }
  return s;
}

void add_synth_command(CLI::App& app) {
  auto* r = new SynthRequest;  // lives as long as the App (the process)
  auto& o = r->options;
  CLI::App* cmd = app.add_subcommand("synth", "synthetic training views from the map (paper §4) into WS/synth.views");
  cmd->add_option("workspace", r->workspace, "the workspace folder")->required();
  cmd->add_option("--per-pose", o.augmentation.per_pose, "candidate poses per training pose")->check(CLI::Range(1, 100000));
  cmd->add_option("--shift", r->shift_m, "shift range in metres (default: outdoor 2.5, indoor 0.25)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--turn", o.augmentation.turn_deg, "turn range in degrees")->check(CLI::Range(0.0, 180.0));
  cmd->add_flag("--no-occlusion", [&o](int64_t) { o.occlusion.enabled = false; },
                "no occlusion rays or inside test (the paper exactly)");
  cmd->add_flag("--no-noise", [&o](int64_t) { o.realism.descriptor_noise = o.realism.pixel_noise = false; },
                "no descriptor or pixel noise (the paper's Net′)");
  cmd->add_flag("--no-outliers", [&o](int64_t) { o.realism.outliers = false; },
                "no random or homography outliers (the paper's Net′°)");
  cmd->add_option("--seed", o.seed, "seed of every random choice")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", o.threads, "threads (default: every core)")->check(CLI::Range(0, 1024));
  cmd->callback(as_bad_input<synth::FormatError>([r] { run_synth(*r); }));
}

}  // namespace sppnet::apps
