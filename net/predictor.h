#pragma once
// Pose regression with a trained model: views → poses, each with every keypoint's contribution — how many
// max-pool units (over every pyramid level and channel) the keypoint wins, the paper's per-feature contribution
// (§5, "Visualizing leveraged image features"). Views are predicted `batch` at a time (1: lowest latency; more:
// throughput); a last, partial batch is filled up with empty views, which cost next to nothing as empty cells are
// skipped. Inference uses the running batch-norm statistics and no dropout.
//
// The grid encoder keeps one random keypoint per cell. Its seed for a view derives from PredictOptions::seed and
// the view's name, so a view's prediction does not depend on the batch size or on the other views of a call.
//
// Positions come out in world coordinates: a model trained in a normalised frame (net/pose_frame.h) has its
// outputs mapped back, in double precision, when built from its checkpoint; a bare NetworkState is taken to
// regress world coordinates (as a raw-target model, or one whose frame apps' load_model folded into its weights).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "net/checkpoint.h"
#include "net/descriptor_standardisation.h"
#include "net/model_config.h"
#include "net/network.h"
#include "net/pose_frame.h"
#include "runtime/context.h"
#include "synth/core/scene.h"

namespace sppnet::net {

struct PredictOptions {
  uint32_t batch = 1;
  uint64_t seed = 0;
  bool contributions = true;  // false: poses only (one pass less)
  // Encodings per view: with K > 1 each view is predicted from K random keypoint choices (encoding k draws what a
  // single encoding with seed `seed + k` draws, so the first is the K = 1 prediction) and the poses are averaged:
  // the centres' mean, the quaternions' mean after aligning their signs with the first, normalised. Costs K
  // inference passes; contributions and filled cells are the first encoding's.
  uint32_t encodings = 1;
};

struct Prediction {
  synth::Pose pose;                      // c: the regressed camera centre; q: normalised, w ≥ 0
  std::vector<int32_t> keypoint_units;   // per keypoint of the view (empty without contributions); 0: not chosen
  int32_t empty_cell_units = 0;          // units won by empty cells (their shared activations)
  uint32_t filled_cells = 0;
};

class Predictor {
 public:
  // `state` as a checkpoint holds it (only the parameters and running statistics are used). Throws
  // std::invalid_argument when its arrays do not fit `config`.
  Predictor(rt::Context& ctx, const ModelConfig& config, const NetworkState& state, const PredictOptions& options = {});
  // The model of a checkpoint: its descriptor standardisation applied to every encoding, its regression frame
  // undone on every prediction.
  Predictor(rt::Context& ctx, const Checkpoint& model, const PredictOptions& options = {});
  ~Predictor();

  std::vector<Prediction> predict(std::span<const synth::View* const> views);
  Prediction predict(const synth::View& view);

  // Max-pool units per view: what the contributions of a view (keypoints and empty cells) add up to.
  int64_t units_per_view() const;

 private:
  PredictOptions opt_;
  ModelConfig config_;
  PoseFrame frame_;  // identity: the network regresses world coordinates
  DescriptorStandardisation descriptors_;  // the checkpoint's; off for a bare state
  std::unique_ptr<Network> net_;
  std::vector<float> cells_, t_zero_, q_zero_, t_, q_;
  std::vector<int32_t> chosen_;
};

// The encoder seed Predictor uses for a view of this name.
uint64_t prediction_seed(uint64_t seed, const std::string& view_name);

}  // namespace sppnet::net
