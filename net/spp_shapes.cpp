#include "net/spp_shapes.h"

#include <cmath>
#include <map>
#include <tuple>

namespace sppnet::net {
namespace {

constexpr int kInputChannels = 133;  // 128-D descriptor + position (2) + sin, cos + log(1+scale)

struct Layer {
  std::string name;
  int in, out;
  bool first;  // input layer: no backward-data product
};

int scaled(int c, double w) { return std::max(1, int(std::lround(c * w))); }

std::vector<Layer> layers(double w) {
  std::vector<Layer> out;
  const int widths[3][4] = {{128, 256, 256, 512}, {128, 128, 128, 128}, {128, 64, 64, 32}};
  for (int br = 0; br < 3; ++br) {
    int in = kInputChannels;
    for (int l = 0; l < 4; ++l) {
      int o = scaled(widths[br][l], w);
      out.push_back({"conv" + std::to_string(br) + "/" + std::to_string(l + 1), in, o, l == 0});
      in = o;
    }
  }
  int pooled = scaled(512, w) + 4 * scaled(128, w) + 16 * scaled(32, w);
  int fc = scaled(1024, w);
  out.push_back({"fc6", pooled, fc, false});
  out.push_back({"fc7", fc, fc, false});
  out.push_back({"fc8_t", fc, 40, false});
  out.push_back({"fc8_q", fc, 40, false});
  out.push_back({"pose_t", 40, 3, false});
  out.push_back({"pose_q", 40, 4, false});
  return out;
}

}  // namespace

std::vector<SppGemm> spp_training_gemms(int grid, int batch, double width) {
  const uint32_t cells = uint32_t(grid * grid * batch);
  std::vector<SppGemm> result;
  std::map<std::tuple<int, uint32_t, uint32_t, uint32_t>, size_t> seen;
  auto add = [&](const std::string& name, GemmOp op, uint32_t m, uint32_t n, uint32_t k) {
    auto key = std::make_tuple(int(op), m, n, k);
    if (auto it = seen.find(key); it != seen.end()) {
      ++result[it->second].count;
      return;
    }
    GemmDims d;
    d.m = m, d.n = n, d.k = k;
    seen[key] = result.size();
    result.push_back({name, op, d.resolved(op, 4), 1});
  };
  for (const Layer& l : layers(width)) {
    uint32_t rows = l.name.rfind("conv", 0) == 0 ? cells : uint32_t(batch);
    // Weights stored out×in: forward x·Wᵀ, backward-data dy·W, backward-weights dyᵀ·x.
    add(l.name + " fwd", GemmOp::NT, rows, l.out, l.in);
    if (!l.first) add(l.name + " bwd-data", GemmOp::NN, rows, l.in, l.out);
    add(l.name + " bwd-weights", GemmOp::TN, l.out, l.in, rows);
  }
  return result;
}

}  // namespace sppnet::net
