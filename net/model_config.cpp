#include "net/model_config.h"

#include <cmath>
#include <stdexcept>

namespace sppnet::net {
namespace {

constexpr int kBranchWidths[3][kConvsPerBranch] = {{128, 256, 256, 512}, {128, 128, 128, 128}, {128, 64, 64, 32}};
constexpr int kHead = 40;

int channels(int c, double parameter_multiplier) {
  return std::max(1, int(std::lround(c * std::sqrt(parameter_multiplier))));
}

}  // namespace

Pooling parse_pooling(const std::string& name) {
  if (name == "spp") return Pooling::Spp;
  if (name == "single") return Pooling::Single;
  if (name == "multi") return Pooling::Multi;
  throw std::invalid_argument("pooling '" + name + "': expected spp, single or multi");
}

const char* pooling_name(Pooling p) {
  switch (p) {
    case Pooling::Spp: return "spp";
    case Pooling::Single: return "single";
    case Pooling::Multi: return "multi";
  }
  return "?";
}

BinPooling parse_bin_pooling(const std::string& name) {
  if (name == "max") return BinPooling::Max;
  if (name == "mean") return BinPooling::Mean;
  throw std::invalid_argument("bin pooling '" + name + "': expected max or mean");
}

const char* bin_pooling_name(BinPooling p) { return p == BinPooling::Mean ? "mean" : "max"; }

void ModelConfig::validate() const {
  if (grid != 16 && grid != 32) throw std::invalid_argument("grid " + std::to_string(grid) + ": expected 16 or 32");
  if (!(parameter_multiplier > 0) || parameter_multiplier > 16)
    throw std::invalid_argument("width (parameter multiplier) " + std::to_string(parameter_multiplier) +
                                ": expected (0, 16]");
  if (finest_level < kPaperFinestLevel || finest_level > kMaxFinestLevel)
    throw std::invalid_argument("finest level " + std::to_string(finest_level) + ": expected " +
                                std::to_string(kPaperFinestLevel) + " or " + std::to_string(kMaxFinestLevel));
  if (finest_level != kPaperFinestLevel && pooling == Pooling::Single)
    throw std::invalid_argument("finest level " + std::to_string(finest_level) +
                                ": pooling single has no branch 2 to pool at it");
}

std::vector<BranchShape> model_branches(const ModelConfig& c) {
  std::vector<BranchShape> out;
  for (int b = 0; b < 3; ++b) {
    if (c.pooling == Pooling::Single && b != 0) continue;
    if (c.pooling == Pooling::Multi && b != 2) continue;
    out.push_back({b, b == 2 ? c.finest_level : b, channels(kBranchWidths[b][kConvsPerBranch - 1], c.parameter_multiplier)});
  }
  return out;
}

int pooled_features(const ModelConfig& c) {
  int f = 0;
  for (const BranchShape& b : model_branches(c)) f += (1 << (2 * b.level)) * b.channels;
  return f;
}

std::vector<LayerShape> model_layers(const ModelConfig& c) {
  c.validate();
  std::vector<LayerShape> out;
  for (const BranchShape& b : model_branches(c)) {
    int in = kInputChannels;
    for (int d = 0; d < kConvsPerBranch; ++d) {
      int o = channels(kBranchWidths[b.index][d], c.parameter_multiplier);
      out.push_back({"conv" + std::to_string(b.index) + "/" + std::to_string(d + 1), in, o, true, true, b.index});
      in = o;
    }
  }
  int fc = channels(1024, c.parameter_multiplier);
  out.push_back({"fc6", pooled_features(c), fc, false, true});
  out.push_back({"fc7", fc, fc, false, true});
  out.push_back({"fc8_t", fc, kHead, false, true});
  out.push_back({"fc8_q", fc, kHead, false, true});
  out.push_back({"pose_t", kHead, 3, false, false});
  out.push_back({"pose_q", kHead, 4, false, false});
  return out;
}

int64_t parameter_count(const ModelConfig& c) {
  int64_t n = 2;  // s_T and s_q
  for (const LayerShape& l : model_layers(c)) {
    n += int64_t(l.in) * l.out + l.out;  // weight + bias
    if (l.per_cell) n += 2 * l.out;      // BatchNorm γ, β
  }
  return n;
}

}  // namespace sppnet::net
