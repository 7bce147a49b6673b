#pragma once
// Records one pyramid level's max (or mean) pooling (shaders/spp_pool.comp): forward into the concatenated fc6 input,
// backward into the branch's map, and the per-feature contribution counts. With a cell_row buffer the map is
// compacted (empty-cell skipping): grid cell i reads map row cell_row[i] (int32, batch·grid² entries), and row 0
// is the one row several cells may share (see shaders/spp_pool.comp).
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
  uint32_t map_rows = 0;         // rows of the map (0: batch·grid², uncompacted)
  bool mean = false;             // each bin's mean instead of its maximum (argmax still names the largest cells)

  uint32_t bins() const { return 1u << (2 * level); }
  uint32_t units() const { return batch * bins() * ch; }  // max-pool units = argmax entries
  uint32_t cells() const { return batch * grid * grid; }
  SppLevelShape resolved() const;
};

class SppPool {
 public:
  explicit SppPool(rt::Context& ctx);

  // y[view, y_off + (bin·ch + c)] = max (mean) over the bin; argmax (units() int32) = the winning (largest) cells.
  void forward(rt::Recording& rec, const SppLevelShape& s, const rt::Buffer& x, const rt::Buffer& y,
               const rt::Buffer& argmax, const rt::Buffer* cell_row = nullptr);
  // dx = 0 except dy routed to each unit's winner (mean: dy / cells to every cell of its bin), summed into the
  // shared row 0 when compacted. Fills dx with zeros first (its first map_rows rows).
  void backward(rt::Recording& rec, const SppLevelShape& s, const rt::Buffer& dy, const rt::Buffer& argmax,
                const rt::Buffer& dx, const rt::Buffer* cell_row = nullptr);
  // counts[cell] += number of units the cell wins (int32 per grid cell; the caller zeroes, levels accumulate).
  void contributions(rt::Recording& rec, const SppLevelShape& s, const rt::Buffer& argmax, const rt::Buffer& counts);

 private:
  rt::Buffer dummy_;  // bound as cell_row when the map is not compacted
  rt::Kernel forward_[2][2], backward_[2][2], shared_grad_[2], contributions_;  // [indexed][mean], [mean]
};

}  // namespace sppnet::net
