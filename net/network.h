#pragma once
// SPP-Net on the device: every buffer of a training step and the recording of its forward pass, loss, backward
// pass and Adam update (paper §3, the PyTorch peer's layer order: Linear → ReLU → BatchNorm per cell, spatial
// pyramid max pooling, fc6/fc7 with ReLU and dropout, 40-D heads with ReLU, linear pose outputs).
// The batch is split into parts of whole views wherever a per-cell tensor would exceed maxStorageBufferRange;
// batch-norm statistics combine all parts, so results do not depend on the split.
// Empty cells are skipped (net/empty_cells.h): each part computes its filled cells and one shared empty row, whose
// multiplicity weights the batch-norm statistics and which pooling reads for every empty cell; results equal the
// dense computation within float32 rounding. The rows computed change with the batch, so recordings depend on the
// uploaded batch's row plan: recording() keeps one per plan.
#include <cstdint>
#include <memory>
#include <vector>

#include "net/batchnorm.h"
#include "net/elementwise.h"
#include "net/empty_cells.h"
#include "net/gemm.h"
#include "net/grid_encoder.h"
#include "net/model_config.h"
#include "net/parameters.h"
#include "net/pose_loss.h"
#include "net/spp_pool.h"
#include "net/step_state.h"
#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/recording.h"

namespace sppnet::net {

struct NetworkOptions {
  ModelConfig config;
  uint32_t batch = 300;
  uint64_t seed = 1;           // parameter initialisation and dropout masks
  float dropout = 0.5f;
  LossNorm norm = LossNorm::L2;
  AdamSettings adam;
  uint32_t max_part_views = 0;  // 0: as many views per part as fit a buffer (tests force small parts)
  bool skip_empty_cells = true;  // false: compute every cell (the reference the skipping is tested against)
  // Inference: each per-cell batch norm folded into its layer's GEMM epilogue as a per-channel scale and shift
  // (false: separate batch-norm passes, the reference the fusion is tested against).
  bool fuse_inference_batchnorm = true;
};

// Everything a checkpoint needs to continue training exactly: parameters, Adam moments, batch-norm running
// statistics (the step counter and epoch belong to the trainer).
struct NetworkState {
  std::vector<float> params, adam_m, adam_v, running_mean, running_var;
};

struct LossValues {
  float loss = 0, t_term = 0, q_term = 0;
};

class Network {
 public:
  Network(rt::Context& ctx, const NetworkOptions& options);
  ~Network();

  const NetworkOptions& options() const { return opt_; }
  const ParameterLayout& layout() const { return layout_; }
  uint32_t cells_per_view() const { return opt_.config.grid * opt_.config.grid; }
  static constexpr uint32_t kInputStride = kEncodedLd;  // the grid encoder's row: 133 channels padded to 4

  // Host ↔ device. `cells` is batch·G·G rows × kInputStride (grid encoder layout); t_gt batch × 3, q_gt batch × 4.
  void upload_batch(const float* cells, const float* t_gt, const float* q_gt);
  void set_step(uint32_t step, float lr);  // StepState of the next replay
  void upload_parameters(const std::vector<float>& w);
  std::vector<float> download_parameters() const;
  std::vector<float> download_gradients() const;
  NetworkState download_state() const;
  void upload_state(const NetworkState& s);  // sizes must match layout() (checked)
  LossValues download_loss() const;
  void download_poses(std::vector<float>& t, std::vector<float>& q) const;  // batch × 3, batch × 4

  // Rows each part computes for the uploaded batch (all its cells when not skipping empty ones).
  std::vector<uint32_t> row_plan() const;

  // What a replay computes.
  enum class Pass {
    TrainLoss,       // forward with batch statistics, dropout and the loss
    TrainGradients,  // TrainLoss, then the backward pass: every gradient
    TrainStep,       // TrainGradients, then Adam on every parameter
    Infer,           // forward with the running statistics: the poses
    // Infer, then per input cell how many max-pool units (over every level and channel) it wins — the paper's
    // per-feature contribution (§5, "Visualizing leveraged image features"): download_contributions()
    InferWithContributions,
  };
  // The recording of a pass for the uploaded batch's row plan, made on first use and replayed for every later batch
  // with the same plan. Eight are kept (real batches differ a little in fill; re-recording costs about a
  // millisecond, the pipelines being shared); a reference stays valid until later calls evict it. Recordings are
  // only made here, so none can be replayed for a batch of another plan.
  rt::Recording& recording(Pass pass);

  std::vector<int32_t> download_contributions() const;  // batch·G·G counts, view-major

 private:
  struct Part;
  struct Branch;
  void allocate();
  // The pieces of the passes (each appends dispatches and the barriers between them), for the current row plan.
  void record_forward(rt::Recording& rec, bool train);  // train: batch statistics, dropout, loss
  void record_backward(rt::Recording& rec);             // after record_forward(rec, true)
  void record_update(rt::Recording& rec);               // Adam on every parameter
  void record_contributions(rt::Recording& rec);        // after a forward pass
  // With `affine` (inference), the layer's batch norm is applied in the epilogue (scale and shift in bn_affine_).
  void record_linear_forward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& x, const rt::Buffer& y,
                             uint32_t rows, bool relu, bool affine = false);
  // dW (+)= dyᵀ·x, db (+)= Σ dy, and dx = dy·W when dx is given.
  void record_linear_backward(rt::Recording& rec, const LayerParams& l, const rt::Buffer& dy, const rt::Buffer& x,
                              uint32_t rows, const rt::Buffer* dx, bool accumulate_dx, bool accumulate_dw);
  BatchNormLayer bn_layer(const LayerParams& l) const;
  float bn_total() const;  // rows the batch statistics cover: every cell of the batch
  SppLevelShape level_shape(const Part& p, size_t branch, uint32_t column) const;

  rt::Context& ctx_;
  NetworkOptions opt_;
  ParameterLayout layout_;
  Gemm gemm_;
  BatchNorm bn_;
  SppPool pool_;
  Elementwise ew_;
  PoseLossKernel loss_;

  std::unique_ptr<rt::Buffer> params_, grads_, adam_m_, adam_v_, bn_mean_, bn_invstd_, run_mean_, run_var_,
      bn_scratch_, bn_affine_, bn_affine_table_, state_, ones_;
  std::vector<std::unique_ptr<Part>> parts_;
  struct CachedRecording;
  std::vector<CachedRecording> recordings_;
  uint64_t recording_uses_ = 0;
  CompactedCells compacted_;  // host staging of one part's compacted upload
  // Batch-level tensors: pooled features, fc activations and their gradients, heads, targets, loss.
  std::unique_ptr<rt::Buffer> features_, d_features_, h6_, d6_, h7_, d7_, ht_, hq_, t_, q_, t_gt_, q_gt_, dh6_, dd6_,
      dh7_, dd7_, dht_, dhq_, dt_, dq_, loss_values_;
  uint32_t features_ld_ = 0;
};

}  // namespace sppnet::net
