#version 450
// One level of the spatial pyramid: max (or, MEAN, mean) pooling of a channels-last (batch·G·G × ch, row stride ld) map into
// 2^level × 2^level bins per view, written straight into its columns of the concatenated fc6 input (row stride
// y_ld, first column y_off), with the winning input row of every unit kept for the backward pass and the
// per-feature contribution maps. CPU twin: net/reference/spp_pool.h.
// INDEXED (empty-cell skipping): the map is compacted, grid cell i reads map row cell_row[i]; row 0 is the one
// row several cells may share (the batch's empty cells), every other row belongs to one cell. Winners are cells.
//   SPP_FORWARD       one invocation per (view, bin, 4 channels): scan the bin's cells in ascending order, strict >
//                     (MEAN: the bin's mean, the winners still kept: the contribution maps count the largest cells)
//   SPP_BACKWARD      one invocation per unit: dx[row of winner, c] = dy[unit] (dx zeroed before; a level's winners
//                     of one channel are distinct cells, so no two units write the same element; INDEXED: units
//                     won by the shared row 0 are left to SPP_SHARED_GRAD)
//   SPP_BACKWARD_MEAN the mean's backward, one invocation per (view, bin, 4 channels): dx[row of every cell of the
//                     bin, 4 channels] = dy[bin] / cells per bin, one vec4 store a cell (llvmpipe runs a store as
//                     a loop over its lanes whatever its width, so a float a store cost 40× the maximum's backward;
//                     dy's four values are loaded once a bin); the row stride's padding channels get 0
//   SPP_SHARED_GRAD   INDEXED only, one invocation per channel: dx[0, c] = Σ dy of the units row 0 wins, summed in
//                     a fixed order (no float atomics: a seed reproduces a run); MEAN: Σ over the bins of their
//                     empty cells' count × dy / cells per bin (grid ≤ 32)
//   SPP_CONTRIBUTIONS one invocation per unit: counts[winner] += 1
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const bool INDEXED = false;
layout(constant_id = 1) const bool MEAN = false;

layout(push_constant) uniform Push {
  uint batch, grid, ch, ld;  // input map
  uint level;
  uint y_ld, y_off;          // pooled output (or its gradient) inside the concatenated features
  uint view_base;            // first view of this part of the batch: its row in the features
} p;

#if !defined(SPP_CONTRIBUTIONS)
layout(std430, binding = 3) readonly buffer CellRow { int cell_row[]; };  // INDEXED: map row of each grid cell
uint row_of(uint cell) { return INDEXED ? uint(cell_row[cell]) : cell; }
#endif

#if defined(SPP_FORWARD)
layout(binding = 0, rgba32f) uniform readonly imageBuffer x4;  // the map as vec4 texels (ld % 4 == 0)
layout(std430, binding = 1) writeonly buffer Y { float y[]; };
layout(std430, binding = 2) writeonly buffer Arg { int argmax[]; };

void main() {
  const uint b = 1u << p.level, cell = p.grid >> p.level, groups = (p.ch + 3) / 4;
  const uint id = flat_invocation();
  if (id >= p.batch * b * b * groups) return;
  const uint g = id % groups, bin = (id / groups) % (b * b), view = id / (groups * b * b);
  const uint by = bin / b, bx = bin % b;
  const uint first = view * p.grid * p.grid + by * cell * p.grid + bx * cell;
  vec4 best = imageLoad(x4, int((row_of(first) * p.ld) / 4 + g));
  uvec4 arg = uvec4(first);
  vec4 sum = vec4(0.0);
  for (uint cy = 0; cy < cell; ++cy)
    for (uint cx = 0; cx < cell; ++cx) {
      uint at = first + cy * p.grid + cx;
      vec4 v = imageLoad(x4, int((row_of(at) * p.ld) / 4 + g));
      sum += v;
      bvec4 better = greaterThan(v, best);
      best = mix(best, v, better);
      arg = mix(arg, uvec4(at), better);
    }
  if (MEAN) best = sum / float(cell * cell);
  for (uint k = 0; k < 4; ++k) {
    uint c = 4 * g + k;
    if (c >= p.ch) break;
    y[(p.view_base + view) * p.y_ld + p.y_off + bin * p.ch + c] = best[k];
    argmax[(view * b * b + bin) * p.ch + c] = int(arg[k]);
  }
}
#elif defined(SPP_BACKWARD) || defined(SPP_SHARED_GRAD) || defined(SPP_BACKWARD_MEAN)
layout(std430, binding = 0) readonly buffer DY { float dy[]; };
layout(std430, binding = 1) readonly buffer Arg { int argmax[]; };
#if defined(SPP_BACKWARD_MEAN)
layout(std430, binding = 2) writeonly buffer DX { vec4 dx4[]; };  // ld % 4 == 0
#else
layout(std430, binding = 2) writeonly buffer DX { float dx[]; };
#endif

// The bin (within its view) of grid cell `within` of a view.
uint bin_of(uint within, uint b, uint cell) { return ((within / p.grid) / cell) * b + (within % p.grid) / cell; }

#if defined(SPP_BACKWARD_MEAN)
void main() {
  const uint b = 1u << p.level, cell = p.grid >> p.level, groups = p.ld / 4, id = flat_invocation();
  if (id >= p.batch * b * b * groups) return;
  const uint g = id % groups, bin = (id / groups) % (b * b), view = id / (groups * b * b);
  const uint at_dy = (p.view_base + view) * p.y_ld + p.y_off + bin * p.ch;
  vec4 v = vec4(0.0);
  for (uint k = 0; k < 4; ++k)
    if (4 * g + k < p.ch) v[k] = dy[at_dy + 4 * g + k];
  v /= float(cell * cell);
  const uint first = view * p.grid * p.grid + (bin / b) * cell * p.grid + (bin % b) * cell;
  for (uint cy = 0; cy < cell; ++cy)
    for (uint cx = 0; cx < cell; ++cx) {
      const uint row = row_of(first + cy * p.grid + cx);  // a cell's own row (INDEXED: but the shared row 0)
      if (!INDEXED || row != 0) dx4[row * groups + g] = v;
    }
}
#elif defined(SPP_BACKWARD)
void main() {
  const uint b = 1u << p.level, unit = flat_invocation();
  if (unit >= p.batch * b * b * p.ch) return;
  const uint view = unit / (b * b * p.ch), within = unit % (b * b * p.ch), c = unit % p.ch;
  const uint row = row_of(uint(argmax[unit]));
  if (INDEXED && row == 0) return;
  dx[row * p.ld + c] = dy[(p.view_base + view) * p.y_ld + p.y_off + within];
}
#else
shared uint empty_cells[1024];  // MEAN: of each bin of the current view (bins ≤ grid² ≤ 32²)

void main() {
  const uint bins = 1u << (2 * p.level), c = flat_invocation();
  float sum = 0.0;
  if (MEAN) {
    // The empty cells of each bin are counted once a view by the whole workgroup (a channel an invocation), so the
    // sum over a view's cells costs its bins, not its cells, per channel. Integer counts and a fixed order of views
    // and bins: a seed reproduces a run.
    const uint b = 1u << p.level, cell = p.grid >> p.level, lid = gl_LocalInvocationIndex;
    for (uint view = 0; view < p.batch; ++view) {
      for (uint i = lid; i < bins; i += gl_WorkGroupSize.x) empty_cells[i] = 0;
      barrier();
      for (uint i = lid; i < p.grid * p.grid; i += gl_WorkGroupSize.x)
        if (cell_row[view * p.grid * p.grid + i] == 0) atomicAdd(empty_cells[bin_of(i, b, cell)], 1u);
      barrier();
      if (c < p.ch)
        for (uint bin = 0; bin < bins; ++bin)
          if (empty_cells[bin] != 0)
            sum += float(empty_cells[bin]) * dy[(p.view_base + view) * p.y_ld + p.y_off + bin * p.ch + c];
      barrier();
    }
    if (c < p.ch) dx[c] = sum / float(cell * cell);
    return;
  }
  if (c >= p.ch) return;
  for (uint view = 0; view < p.batch; ++view)
    for (uint bin = 0; bin < bins; ++bin)
      if (cell_row[argmax[(view * bins + bin) * p.ch + c]] == 0)
        sum += dy[(p.view_base + view) * p.y_ld + p.y_off + bin * p.ch + c];
  dx[c] = sum;
}
#endif
#elif defined(SPP_CONTRIBUTIONS)
layout(std430, binding = 0) readonly buffer Arg { int argmax[]; };
layout(std430, binding = 1) buffer Counts { int counts[]; };

void main() {
  const uint b = 1u << p.level, unit = flat_invocation();
  if (unit < p.batch * b * b * p.ch) atomicAdd(counts[argmax[unit]], 1);
}
#endif
