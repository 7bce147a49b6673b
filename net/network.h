#pragma once
// SPP-Net on the device, its public face: host I/O (batches, parameters, state, losses, poses, contribution counts)
// and the cache of recorded passes. Its buffers are grouped in net/network_buffers.h, its passes recorded by
// net/network_recorder.h (the layer order is described there).
// The batch is split into parts of whole views wherever a per-cell tensor would exceed maxStorageBufferRange;
// batch-norm statistics combine all parts, so results do not depend on the split.
// Empty cells are skipped (net/empty_cells.h): each part computes its filled cells and one shared empty row, whose
// multiplicity weights the batch-norm statistics and which pooling reads for every empty cell; results equal the
// dense computation within float32 rounding. The rows computed change with the batch, so recordings depend on the
// uploaded batch's row plan: recording() keeps one per plan.
#include <cstdint>
#include <memory>
#include <vector>

#include "net/empty_cells.h"
#include "net/grid_encoder.h"
#include "net/network_buffers.h"
#include "net/network_options.h"
#include "net/network_recorder.h"
#include "net/parameters.h"
#include "runtime/context.h"
#include "runtime/recording_chain.h"

namespace sppnet::net {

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

  using Pass = NetworkPass;  // what a replay computes
  // The recording of a pass for the uploaded batch's row plan, made on first use and replayed for every later batch
  // with the same plan. Eight are kept (real batches differ a little in fill; re-recording costs about a
  // millisecond, the pipelines being shared); a reference stays valid until later calls evict it. Recordings are
  // only made here, so none can be replayed for a batch of another plan. A data-parallel network's training
  // passes are chains cut where the ranks exchange sums; every other recording is one command buffer.
  rt::RecordingChain& recording(Pass pass);
  // Seconds the replays since the last call spent in data-parallel exchanges (0 for a network of its own).
  double take_exchange_seconds();

  std::vector<int32_t> download_contributions() const;  // batch·G·G counts, view-major

 private:
  rt::Context& ctx_;
  NetworkOptions opt_;
  ParameterLayout layout_;
  NetworkBuffers buf_;
  NetworkRecorder recorder_;  // reads opt_, layout_ and buf_
  struct CachedRecording;
  std::vector<CachedRecording> recordings_;
  uint64_t recording_uses_ = 0;
  CompactedCells compacted_;  // host staging of one part's compacted upload
};

}  // namespace sppnet::net
