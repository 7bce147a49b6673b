#include "net/adam.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

constexpr uint32_t kGroup = 64;  // local_size_x of shaders/adam.comp
constexpr uint32_t kUnitsPerInvocation[2] = {16, 4};  // shaders/adam.comp's UNITS: single elements, vec4

struct AdamPush { uint32_t units, first; float beta1, beta2, eps, weight_decay; };

}  // namespace

Adam::Adam(rt::Context& ctx)
    : kernel_(ctx, {"adam", 5, 0, sizeof(AdamPush), {{0, 0}}}), kernel4_(ctx, {"adam", 5, 0, sizeof(AdamPush), {{0, 1}}}) {}

void Adam::step(rt::Recording& rec, uint32_t n, const rt::Buffer& w, const rt::Buffer& g, const rt::Buffer& m,
                const rt::Buffer& v, const rt::Buffer& state, const AdamSettings& s) {
  for (const rt::Buffer* b : {&w, &g, &m, &v}) {
    if (uint64_t(n) * sizeof(float) > b->bytes())
      throw std::invalid_argument("adam: buffer '" + b->name() + "' holds fewer than " + std::to_string(n) + " floats");
  }
  // Whole vec4 first, then the last n % 4 elements one by one; the two touch different elements (no barrier).
  auto dispatch = [&](const rt::Kernel& k, uint32_t units, uint32_t first, uint32_t per_invocation) {
    rec.dispatch(k, {&w, &g, &m, &v, &state}, AdamPush{units, first, s.beta1, s.beta2, s.eps, s.weight_decay},
                 rt::groups_for((uint64_t(units) + per_invocation - 1) / per_invocation, kGroup));
  };
  if (n / 4) dispatch(kernel4_, n / 4, 0, kUnitsPerInvocation[1]);
  if (n % 4) dispatch(kernel_, n % 4, n / 4 * 4, kUnitsPerInvocation[0]);
}

}  // namespace sppnet::net
