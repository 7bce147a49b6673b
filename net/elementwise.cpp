#include "net/elementwise.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

constexpr uint32_t kGroup = 64;  // local_size_x of the element-wise shaders

void require(const rt::Buffer& b, uint32_t n, const char* op) {
  if (uint64_t(n) * sizeof(float) > b.bytes())
    throw std::invalid_argument(std::string(op) + ": buffer '" + b.name() + "' holds fewer than " + std::to_string(n) +
                                " floats");
}

struct CountPush { uint32_t n; };
struct DropoutPush { uint32_t n, seed; float p; uint32_t offset; };

}  // namespace

Elementwise::Elementwise(rt::Context& ctx)
    : relu_backward_(ctx, {"relu_backward", 3, 0, sizeof(CountPush), {}}),
      dropout_(ctx, {"dropout", 3, 0, sizeof(DropoutPush), {}}) {}

void Elementwise::relu_backward(rt::Recording& rec, uint32_t n, const rt::Buffer& y, const rt::Buffer& dy,
                                const rt::Buffer& dx) {
  for (const rt::Buffer* b : {&y, &dy, &dx}) require(*b, n, "relu_backward");
  rec.dispatch(relu_backward_, {&y, &dy, &dx}, CountPush{n}, rt::groups_for(n, kGroup));
}

void Elementwise::dropout(rt::Recording& rec, uint32_t n, const rt::Buffer& x, const rt::Buffer& y,
                          const rt::Buffer& state, uint32_t seed, float p, uint32_t offset) {
  if (!(p >= 0.f && p < 1.f)) throw std::invalid_argument("dropout: p = " + std::to_string(p) + " outside [0, 1)");
  require(x, n, "dropout");
  require(y, n, "dropout");
  rec.dispatch(dropout_, {&x, &y, &state}, DropoutPush{n, seed, p, offset}, rt::groups_for(n, kGroup));
}

}  // namespace sppnet::net
