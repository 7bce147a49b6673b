#pragma once
// The shape of an SPP-Net (paper §3, Table 1): three branches of four 1×1 convolutions (Linear → ReLU → BatchNorm
// per cell), max (or mean) pooling at pyramid levels 0/1/2, fc6/fc7, two 40-D heads, translation (3) and quaternion (4).
// One source of truth for layer sizes: the trainer, the parameter count and the benchmarks all read it.
#include <cstdint>
#include <string>
#include <vector>

namespace sppnet::net {

// Which pooling levels feed fc6 (the paper's architecture ablation, Fig. "comparison3").
enum class Pooling {
  Spp,     // levels 0 + 1 + 2, each from its own branch: 512 + 4·128 + 16·32 = 1536 features
  Single,  // level 0 only (branch 0, global max): 512 features
  Multi,   // level 2 only (branch 2, 4×4 bins): 16·32 = 512 features
};
Pooling parse_pooling(const std::string& name);  // "spp" | "single" | "multi"; throws std::invalid_argument
const char* pooling_name(Pooling p);

// What a pyramid bin keeps of its cells: their maximum (the paper's), or their mean (not in the paper): one cell
// decides a maximum, so a keypoint the map cannot explain can set a unit; a mean gives each cell 1/n of it.
enum class BinPooling { Max, Mean };
BinPooling parse_bin_pooling(const std::string& name);  // "max" | "mean"; throws std::invalid_argument
const char* bin_pooling_name(BinPooling p);

constexpr int kInputChannels = 133;  // 128-D descriptor + in-cell position (2) + sin θ, cos θ + log(1+s)
constexpr int kConvsPerBranch = 4;   // 1×1 convolutions of each branch, before its pyramid level is pooled
constexpr int kPaperFinestLevel = 2;  // branch 2's pyramid level in the paper: 4×4 bins
constexpr int kMaxFinestLevel = 3;    // 8×8 bins: 2×2 cells each at grid 16

struct ModelConfig {
  int grid = 16;          // G: 16 indoor, 32 outdoor
  // The paper's "width" (its size study, Tables 4–5): a multiplier of the parameter count, not a width of anything.
  // Every channel count of the convolutions and fully connected layers scales by its square root (0.25 halves them,
  // 4 doubles them; the 40-D heads stay). 1 is the paper's network. The CLI's --width and the checkpoint's and
  // JSON's "width" field hold it.
  double parameter_multiplier = 1.0;
  Pooling pooling = Pooling::Spp;
  BinPooling bin_pooling = BinPooling::Max;
  // The level branch 2 is pooled at: 2 (the paper's 4×4 bins) or 3 (8×8 bins, not in the paper: a finer layout of
  // where in the image each feature lies, for position; 4 times branch 2's pooled features).
  int finest_level = kPaperFinestLevel;

  void validate() const;  // throws std::invalid_argument naming the bad field
  // Every field: two configurations are the same network only if all of them agree.
  bool operator==(const ModelConfig&) const = default;
};

struct LayerShape {
  std::string name;   // "conv<branch>/<depth>", "fc6", "fc7", "fc8_t", "fc8_q", "pose_t", "pose_q"
  int in = 0, out = 0;
  bool per_cell = false;   // a 1×1 convolution applied to every grid cell (followed by ReLU and BatchNorm)
  bool relu = false;       // ReLU after the layer (all but the pose outputs)
  int branch = -1;         // 0..2 for convolutions
};

struct BranchShape {
  int index = 0;   // 0..2
  int level = 0;   // pyramid level pooled from this branch
  int channels = 0;
};

std::vector<BranchShape> model_branches(const ModelConfig& c);
// The convolutions branch by branch (model_branches() order, kConvsPerBranch each), then fc6 … pose_q.
std::vector<LayerShape> model_layers(const ModelConfig& c);
int pooled_features(const ModelConfig& c);
// Weights, biases, BatchNorm γ/β and the two loss log-variances: 3,055,569 for the paper's network.
int64_t parameter_count(const ModelConfig& c);

}  // namespace sppnet::net
