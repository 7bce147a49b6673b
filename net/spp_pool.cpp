#include "net/spp_pool.h"

#include <stdexcept>
#include <string>

namespace sppnet::net {
namespace {

struct SppPush {
  uint32_t batch, grid, ch, ld, level, y_ld, y_off, view_base;
};

SppPush push_of(const SppLevelShape& s) {
  return {s.batch, s.grid, s.ch, s.ld, s.level, s.y_ld, s.y_off, s.view_base};
}

void require(const rt::Buffer& b, uint64_t elems, const char* what) {
  if (elems * 4 > b.bytes())
    throw std::invalid_argument(std::string("spp_pool: ") + what + " buffer '" + b.name() + "' needs " +
                                std::to_string(elems) + " elements");
}

// `images`: the bindings read as storage texel buffers (imageLoad).
rt::KernelDesc desc(const char* shader, uint32_t buffers, uint32_t images, bool indexed, bool mean = false) {
  return {shader, buffers, 0, sizeof(SppPush), {{0, uint32_t(indexed)}, {1, uint32_t(mean)}}, images};
}

}  // namespace

SppLevelShape SppLevelShape::resolved() const {
  SppLevelShape s = *this;
  if (!s.ld) s.ld = (ch + 3) / 4 * 4;
  if (!s.y_ld) s.y_ld = bins() * ch;
  if (!s.map_rows) s.map_rows = cells();
  if (s.grid == 0 || (s.grid >> s.level) << s.level != s.grid || (s.grid >> s.level) == 0)
    throw std::invalid_argument("spp_pool: grid " + std::to_string(grid) + " does not split into 2^" +
                                std::to_string(level) + " bins per side");
  if (s.ld % 4 || s.ld < s.ch) throw std::invalid_argument("spp_pool: row stride must be a multiple of 4 ≥ ch");
  if (s.y_off + bins() * ch > s.y_ld) throw std::invalid_argument("spp_pool: level does not fit its output rows");
  return s;
}

SppPool::SppPool(rt::Context& ctx)
    : dummy_(ctx, 16, "spp-unused"),
      forward_{{{ctx, desc("spp_pool_forward", 4, 0b0001, false, false)},
                {ctx, desc("spp_pool_forward", 4, 0b0001, false, true)}},
               {{ctx, desc("spp_pool_forward", 4, 0b0001, true, false)},
                {ctx, desc("spp_pool_forward", 4, 0b0001, true, true)}}},
      backward_{{{ctx, desc("spp_pool_backward", 4, 0, false)}, {ctx, desc("spp_pool_backward_mean", 4, 0, false)}},
                {{ctx, desc("spp_pool_backward", 4, 0, true)}, {ctx, desc("spp_pool_backward_mean", 4, 0, true)}}},
      shared_grad_{{ctx, desc("spp_shared_grad", 4, 0, true, false)}, {ctx, desc("spp_shared_grad", 4, 0, true, true)}},
      contributions_(ctx, desc("spp_contributions", 2, 0, false)) {}

void SppPool::forward(rt::Recording& rec, const SppLevelShape& shape, const rt::Buffer& x, const rt::Buffer& y,
                      const rt::Buffer& argmax, const rt::Buffer* cell_row) {
  SppLevelShape s = shape.resolved();
  require(x, uint64_t(s.map_rows) * s.ld, "input");
  require(y, uint64_t(s.view_base + s.batch) * s.y_ld, "output");
  require(argmax, s.units(), "argmax");
  if (cell_row) require(*cell_row, s.cells(), "cell-row");
  rec.dispatch(forward_[cell_row != nullptr][s.mean], {&x, &y, &argmax, cell_row ? cell_row : &dummy_}, push_of(s),
               rt::groups_for(uint64_t(s.batch) * s.bins() * ((s.ch + 3) / 4), 64),
               "spp_pool_forward L" + std::to_string(s.level));
}

void SppPool::backward(rt::Recording& rec, const SppLevelShape& shape, const rt::Buffer& dy, const rt::Buffer& argmax,
                       const rt::Buffer& dx, const rt::Buffer* cell_row) {
  SppLevelShape s = shape.resolved();
  require(dx, uint64_t(s.map_rows) * s.ld, "input-gradient");
  require(dy, uint64_t(s.view_base + s.batch) * s.y_ld, "output-gradient");
  require(argmax, s.units(), "argmax");
  if (cell_row) require(*cell_row, s.cells(), "cell-row");
  if (cell_row && s.mean && s.grid > 32)
    throw std::invalid_argument("spp_pool: mean bins over a compacted map need a grid of at most 32");
  rec.fill(dx, 0, uint64_t(s.map_rows) * s.ld * 4);  // the map's rows only: a part may compute fewer than it holds
  const rt::Buffer* row = cell_row ? cell_row : &dummy_;
  // The maximum's backward runs per unit, the mean's per (view, bin, 4 channels of the row stride).
  rec.dispatch(backward_[cell_row != nullptr][s.mean], {&dy, &argmax, &dx, row}, push_of(s),
               rt::groups_for(s.mean ? uint64_t(s.batch) * s.bins() * (s.ld / 4) : s.units(), 64),
               "spp_pool_backward L" + std::to_string(s.level));
  // The shared row's sum writes only row 0, which the scatter above leaves alone: no barrier between them.
  if (cell_row)
    rec.dispatch(shared_grad_[s.mean], {&dy, &argmax, &dx, row}, push_of(s), rt::groups_for(s.ch, 64),
                 "spp_pool_backward shared L" + std::to_string(s.level));
}

void SppPool::contributions(rt::Recording& rec, const SppLevelShape& shape, const rt::Buffer& argmax,
                            const rt::Buffer& counts) {
  SppLevelShape s = shape.resolved();
  require(argmax, s.units(), "argmax");
  require(counts, s.cells(), "counts");
  rec.dispatch(contributions_, {&argmax, &counts}, push_of(s), rt::groups_for(s.units(), 64), "spp_contributions");
}

}  // namespace sppnet::net
