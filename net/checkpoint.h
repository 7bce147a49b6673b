#pragma once
// A training checkpoint (WS/models/*.sppc): the model's configuration, where training stands and every array
// needed to continue exactly (NetworkState). Framed as every file sppnet writes (synth/core/checked_file.h, the
// core that net/ links). Layout, all little-endian:
//
//   offset 0   4 bytes   magic "SPPC"
//          4   uint32    format version (kCheckpointVersion, or kCheckpointVersionWithPartialLog)
//          8   uint64    size of the whole file in bytes, checksum included (tells truncation from corruption)
//         16   int32     grid
//         20   uint32    pooling (0 spp, 1 single, 2 multi), plus 3 for mean bins (BinPooling::Mean)
//         24   float64   width (ModelConfig::parameter_multiplier)
//         32   uint32    parameter floats P (ParameterLayout::floats of the layer-by-layer order)
//         36   uint32    statistics floats S (ParameterLayout::stat_floats)
//         40   uint32    epoch (completed epochs)
//         44   uint32    step (completed optimizer steps)
//         48   uint64    seed
//         56   float32   base learning rate
//         60   uint32    warm-up steps (0, reserved, in version 1)
//         64   …         (versions 2 and 3) the regression frame and training settings, to byte 128
//        128   float32   (version 3 or 4, flag 4 set) descriptor means[128], then deviations[128]
//          …   (version 4, flag 8 set) the partial log row: uint32 steps, uint32 0, float64 sums of loss, t term
//              and q term over those steps, float64 seconds
//          …   (version 5, flag 16 set) the recipe record: uint32 bytes, then that many bytes of JSON (the recipe a
//              run was made with, apps/recipe/recipe.h; the engine keeps it, never reads it)
//          …   float32   params[P], adam_m[P], adam_v[P], running_mean[S], running_var[S], every tensor layer by
//              layer (LayoutOrder::LayerByLayer; in memory the first convolutions are grouped, net/parameters.h)
//   size − 4   uint32    CRC-32 (zlib) of every byte before it
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "net/descriptor_standardisation.h"
#include "net/model_config.h"
#include "net/network.h"
#include "net/pose_frame.h"
#include "synth/core/format_error.h"

namespace sppnet::net {

// Written; versions 1 to 5 are read. A checkpoint taken inside a log row's window (PartialLogRow) is written as
// version 4, so that builds without the partial row refuse it rather than resume with a different log.
inline constexpr uint32_t kCheckpointVersion = 3;
inline constexpr uint32_t kCheckpointVersionWithPartialLog = 4;
inline constexpr uint32_t kCheckpointVersionWithRecipe = 5;  // written only when a recipe is recorded

// Bad checkpoint files; the message names the file, what was expected and what was found.
class CheckpointError : public synth::FormatError {
 public:
  CheckpointError(const std::string& path, const std::string& expected, const std::string& found);
  explicit CheckpointError(const synth::FormatError& e) : synth::FormatError(e) {}  // the framing's, as is
};

// How a checkpoint was trained: what a resumed run must continue with (TrainOptions holds the same fields).
struct TrainingSettings {
  float lr = 1e-3f;               // base learning rate
  uint32_t lr_step_epochs = 100;  // epochs between drops
  uint32_t lr_step_steps = 0;     // > 0: steps between drops instead (stored in the same word, with a flag)
  float lr_factor = 0.1f;
  uint32_t warmup_steps = 0;      // linear learning-rate ramp (0 in files written before it existed)
  uint32_t batch = 300;
  float dropout = 0.5f;
  float weight_decay = 1e-5f;
  bool normalised_targets = true;  // false: the paper's raw world coordinates
  uint64_t views = 0;              // size of the view source trained on
  bool operator==(const TrainingSettings&) const = default;
};

// The training log's row that a checkpoint falls inside: the sums over the steps since the last full row, so that
// a resumed run writes the very row an uninterrupted one would (steps 0: the checkpoint ends a row).
struct PartialLogRow {
  uint32_t steps = 0;
  double loss = 0, t_term = 0, q_term = 0;  // sums over those steps, not means
  double seconds = 0;
  bool operator==(const PartialLogRow&) const = default;
};

struct Checkpoint {
  uint32_t version = kCheckpointVersion;  // as read; a version 1 file knows only training.lr of its settings
  ModelConfig config;
  uint32_t epoch = 0;  // completed epochs
  uint32_t step = 0;   // completed optimizer steps (a run that stopped on a step budget may end mid-epoch)
  uint64_t seed = 1;
  TrainingSettings training;
  PoseFrame frame;     // positions were regressed as (c − centre) / scale; identity for raw targets
  DescriptorStandardisation descriptors;  // off in files before version 3
  PartialLogRow partial_log;              // none in files before version 4
  std::string recipe;                     // the recipe record (JSON text); empty: none (always before version 5)
  NetworkState state;
};

// Atomic: written to a temporary file in the same folder, then renamed over `path`. Throws CheckpointError when
// the arrays do not fit the configuration or the file cannot be written.
void write_checkpoint(const std::string& path, const Checkpoint& c);

// Checks magic, version, size, checksum, configuration and array sizes, in that order.
Checkpoint read_checkpoint(const std::string& path);

// Refuses (CheckpointError naming `path`) a checkpoint whose configuration is not `expected`.
void require_config(const Checkpoint& c, const ModelConfig& expected, const std::string& path);

std::string describe_config(const ModelConfig& c);  // "grid 16, width 1, pooling spp"

// The settings in which `wanted` differs from what checkpoint `c` was trained with, as "lr 0.001 (now 0.002)",
// "batch 300 (now 10)", …; empty when they agree. A version 1 checkpoint is compared on its lr and raw targets only.
std::vector<std::string> training_changes(const Checkpoint& c, const TrainingSettings& wanted);

// Whether every parameter and batch-norm statistic is finite (the Adam moments are not needed to predict).
bool has_finite_weights(const NetworkState& s);

}  // namespace sppnet::net
