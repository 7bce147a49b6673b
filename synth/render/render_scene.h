#pragma once
// A rendered demo place on disk, what `sppnet scene render` writes and the map builder reads:
//
//   DIR/images/train/frame-00000.png …     the training path's frames
//   DIR/images/test/frame-00000.png …      the test path's frames (off the training path)
//   DIR/sparse/cameras.txt, images.txt, points3D.txt
//                                          COLMAP text model of ALL images with their exact poses (one PINHOLE
//                                          camera; names relative to DIR/images; no points2D; no points)
//   DIR/dataset_train.txt, dataset_test.txt
//                                          Cambridge-style lists: images/train/frame-00000.png X Y Z W P Q R
//   DIR/render.json                        preset, seed, kind, intrinsics, counts, metres_per_unit, paths
//
// The folder is written whole or not at all: into DIR.tmp-PID, renamed at the end. An existing DIR is replaced
// only when it is empty or a previous render (it has render.json); anything else is refused.
#include <cstdint>
#include <functional>
#include <string>

#include "synth/render/scene_description.h"
#include "synth/core/scene.h"

namespace sppnet::synth::render {

struct RenderSettings {
  std::string preset;   // recorded in render.json (the description's name when empty)
  int train_frames = 0;  // 0: the description's count
  int test_frames = 0;
  int width = 640, height = 480;
  uint64_t seed = 1;    // textures and path jitter
  int threads = 0;      // 0: all cores
};

struct RenderReport {
  std::string output;
  int train = 0, test = 0;
  Intrinsics camera;
  double texture_seconds = 0;    // drawing the textures and building the BVH
  double render_seconds = 0;     // ray casting all frames (wall clock, without writing them)
  double cpu_seconds = 0;        // CPU time of all threads while rendering and writing the frames
  double total_seconds = 0;
  double max_sky_fraction = 0;   // of any frame's rays
};

// Called after each frame with the split ("train" or "test"), frames done and frames in that split.
using FrameProgress = std::function<void(const std::string& split, int done, int total)>;

// Renders both paths of `scene` into `output`; FormatError / std::invalid_argument for bad settings or a folder
// that is not ours to replace, with nothing written.
RenderReport render_dataset(const SceneDescription& scene, const RenderSettings& settings, const std::string& output,
                            const FrameProgress& progress = {});

// The frame's name relative to DIR/images, e.g. "train/frame-00007.png".
std::string frame_name(const std::string& split, int index);

inline constexpr const char* kRenderFile = "render.json";

}  // namespace sppnet::synth::render
