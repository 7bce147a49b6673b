#include "net/spp_shapes.h"

#include "net/model_config.h"
#include "net/parameters.h"

#include <map>
#include <tuple>

namespace sppnet::net {

std::vector<SppGemm> spp_training_gemms(int grid, int batch, double parameter_multiplier) {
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
  ModelConfig config;
  config.grid = grid;
  config.parameter_multiplier = parameter_multiplier;
  // Every branch's first convolution runs as one product over their shared input (ParameterLayout::first_layers).
  const ParameterLayout layout(config);
  std::vector<LayerShape> layers{layout.first_layers().shape};
  for (size_t i = 0; i < layout.layers.size(); ++i)
    if (!layout.is_first_layer(i))
      layers.push_back(layout.layers[i].shape);
  for (const LayerShape& l : layers) {
    uint32_t rows = l.per_cell ? cells : uint32_t(batch);
    // Weights stored out×in: forward x·Wᵀ, backward-data dy·W, backward-weights dyᵀ·x. The input layers need no
    // backward-data product.
    add(l.name + " fwd", GemmOp::NT, rows, l.out, l.in);
    if (l.in != kInputChannels) add(l.name + " bwd-data", GemmOp::NN, rows, l.in, l.out);
    add(l.name + " bwd-weights", GemmOp::TN, l.out, l.in, rows);
  }
  return result;
}

}  // namespace sppnet::net
