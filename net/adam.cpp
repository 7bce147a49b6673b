#include "net/adam.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

constexpr uint32_t kGroup = 64;                      // local_size_x of shaders/adam.comp
constexpr uint32_t kElementsPerInvocation = 16;      // shaders/adam.comp's ELEMENTS_PER_INVOCATION

struct AdamPush { uint32_t n; float beta1, beta2, eps, weight_decay; };

}  // namespace

Adam::Adam(rt::Context& ctx) : kernel_(ctx, {"adam", 5, 0, sizeof(AdamPush), {}}) {}

void Adam::step(rt::Recording& rec, uint32_t n, const rt::Buffer& w, const rt::Buffer& g, const rt::Buffer& m,
                const rt::Buffer& v, const rt::Buffer& state, const AdamSettings& s) {
  for (const rt::Buffer* b : {&w, &g, &m, &v}) {
    if (uint64_t(n) * sizeof(float) > b->bytes())
      throw std::invalid_argument("adam: buffer '" + b->name() + "' holds fewer than " + std::to_string(n) + " floats");
  }
  rec.dispatch(kernel_, {&w, &g, &m, &v, &state}, AdamPush{n, s.beta1, s.beta2, s.eps, s.weight_decay},
               rt::groups_for((uint64_t(n) + kElementsPerInvocation - 1) / kElementsPerInvocation, kGroup));
}

}  // namespace sppnet::net
