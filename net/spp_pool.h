#pragma once
// Records one pyramid level's max pooling (shaders/spp_pool.comp): forward into the concatenated fc6 input,
// backward into the branch's map, and the per-feature contribution counts.
#include <cstdint>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/kernel.h"
#include "runtime/recording.h"

namespace sppnet::net {

struct SppLevelShape {
  uint32_t batch = 0, grid = 0, ch = 0;
  uint32_t ld = 0;            // row stride of the map (multiple of 4; 0 = ch rounded up to 4)
  uint32_t level = 0;         // bins per side: 2^level
  uint32_t y_ld = 0, y_off = 0;  // row stride and first column of this level in the pooled features (0: tight)
  uint32_t view_base = 0;        // row of this part's first view in the pooled features (batch split in parts)

  uint32_t bins() const { return 1u << (2 * level); }
  uint32_t units() const { return batch * bins() * ch; }  // max-pool units = argmax entries
  SppLevelShape resolved() const;
};

class SppPool {
 public:
  explicit SppPool(rt::Context& ctx);

  // y[view, y_off + (bin·ch + c)] = max over the bin; argmax (units() int32) = the winning rows.
  void forward(rt::Recording& rec, const SppLevelShape& s, const rt::Buffer& x, const rt::Buffer& y,
               const rt::Buffer& argmax);
  // dx = 0 except dy routed to each unit's winner. Fills dx with zeros first (the whole buffer).
  void backward(rt::Recording& rec, const SppLevelShape& s, const rt::Buffer& dy, const rt::Buffer& argmax,
                const rt::Buffer& dx);
  // counts[row] += number of units the row wins (int32 per row; the caller zeroes, levels accumulate).
  void contributions(rt::Recording& rec, const SppLevelShape& s, const rt::Buffer& argmax, const rt::Buffer& counts);

 private:
  rt::Kernel forward_, backward_, contributions_;
};

}  // namespace sppnet::net
