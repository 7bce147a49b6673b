#pragma once
// `sppnet scene render --preset courtyard|room -o DIR`: a demo place rendered into images with exact poses
// (layout in synth/render/render_scene.h), with progress and a summary on stdout. `render_scene` is the same for
// other verbs (`sppnet demo`). Registered by the `sppnet` executable only (it needs OpenCV and Embree).
#include <cmath>
#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace sppnet::apps {

struct RenderOptions {
  std::string preset = "courtyard";  // a built-in place (assets/<preset>.json)
  std::string scene_file;            // or a description file of one's own (overrides preset)
  std::string output;                // -o DIR
  int train = 0, test = 0;           // frames per path; 0: the description's counts
  // Another route off the training path than the description's test path (both NaN: the description's): a
  // validation route, to choose settings on views other than the test views.
  double test_offset = NAN, test_turn_deg = NAN;
  int width = 640, height = 480;
  uint64_t seed = 1;
  int threads = 0;                   // 0: all cores
  bool quiet = false;                // no progress lines (the summary is returned either way)
};

struct RenderSummary {
  std::string output;
  std::string kind;  // "outdoor" | "indoor"
  int train = 0, test = 0;
  double seconds = 0;            // in all
  double texture_seconds = 0;    // textures and BVH
  double seconds_per_frame = 0;  // ray casting only
  double cpu_seconds_per_frame = 0;  // CPU time per frame, rendering and writing (all threads)
};

// Renders the place; std::invalid_argument / synth::FormatError for bad options, nothing written then.
RenderSummary render_scene(const RenderOptions& options);

void add_scene_command(CLI::App& app);

}  // namespace sppnet::apps
