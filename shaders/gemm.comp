#version 450
// C = op(A)·op(B) [+ bias] [+ C] [ReLU] [· scale + shift], float32, row-major, one source for three layouts:
//   OP_NN  A: M×K, B: K×N     (forward of x·W with W stored K×N; backward-data with W stored N×K)
//   OP_NT  A: M×K, B: N×K     (forward of a layer whose weight is stored out×in)
//   OP_TN  A: K×M, B: K×N     (backward-weights: reduction over the M cells of a batch)
// Every invocation owns a TM × (4·TN4) register tile of C. All loads are vec4 along each matrix's contiguous
// dimension, so leading dimensions and offsets must be multiples of 4 floats (the caller pads; padding may hold
// anything, Inf and NaN included: it never reaches a stored result). K need not be a multiple of 4: the vec4 that
// holds K's tail also holds padding, so the tail k's are masked to zero in A and in B alike (0 · Inf is NaN).
//
// Why this shape on lavapipe (BENCHMARKS.md): llvmpipe turns every storage-buffer load into a branchy loop over the
// 8 SIMD lanes but a texel fetch into a plain gather, so A and B are texel buffers; a register tile reuses each
// loaded value TM or 4·TN4 times, and k innermost keeps spilled accumulators' traffic low. GPUs run the same source
// with their own tile.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint TM = 4;       // rows of C per invocation (multiple of 4 for OP_TN)
layout(constant_id = 3) const uint TN4 = 2;      // vec4 column groups of C per invocation
layout(constant_id = 4) const bool BIAS = false;        // C += bias[n]
layout(constant_id = 5) const bool ACCUMULATE = false;  // C += previous C (β = 1)
layout(constant_id = 6) const bool RELU = false;        // C = max(C, 0) after bias/accumulate
layout(constant_id = 7) const uint FIXED_K = 0;         // >0: K known at pipeline creation (loop fully unrolled)
layout(constant_id = 8) const bool AFFINE = false;      // C = C·scale[n] + shift[n] last (batch norm at inference)
layout(constant_id = 9) const bool WHOLE_VEC4 = false;  // n, ldc and c_off multiples of 4: C stored as whole vec4
// >0: only this many invocations along x sit side by side on columns (a divisor of the workgroup's x); the rest of
// x is stacked on rows. lavapipe runs 8 consecutive x as the lanes of one vector, so a product narrower than eight
// invocations' columns keeps every lane busy this way.
layout(constant_id = 10) const uint LANE_COLS = 0;

// A and B are read as uniform texel buffers of vec4: llvmpipe turns texel fetches into plain vector gathers, while
// every storage-buffer load becomes a branchy loop over the lanes (BENCHMARKS.md).
layout(binding = 0) uniform samplerBuffer texA;
layout(binding = 1) uniform samplerBuffer texB;
#define a4(i) texelFetch(texA, int(i))
#define b4(i) texelFetch(texB, int(i))
layout(std430, binding = 2) buffer BufC { vec4 c4[]; };  // C (a float at c4[i / 4][i % 4])
layout(std430, binding = 3) readonly buffer BufBias { float bias[]; };
layout(std430, binding = 4) readonly buffer BufAffine { float affine[]; };  // scale at scale_off, shift at shift_off

layout(push_constant) uniform Push {
  uint m, n, k;              // C is m×n, reduction length k
  uint lda, ldb, ldc;        // leading dimensions in floats (multiples of 4)
  uint a_off, b_off, c_off;  // offsets in floats (multiples of 4)
  uint bias_off;
  uint scale_off, shift_off;  // AFFINE
} p;

const uint TNC = 4 * TN4;

void main() {
  const uint K = FIXED_K > 0 ? FIXED_K : p.k;
  const uint xc = LANE_COLS > 0 ? LANE_COLS : gl_WorkGroupSize.x;  // invocations side by side on columns
  const uint x_rows = gl_WorkGroupSize.x / xc;                        // and stacked on rows, per y
  const uint row0 = ((gl_WorkGroupID.y * gl_WorkGroupSize.y + gl_LocalInvocationID.y) * x_rows +
                     gl_LocalInvocationID.x / xc) * TM;
  const uint col0 = (gl_WorkGroupID.x * xc + gl_LocalInvocationID.x % xc) * TNC;
  if (row0 >= p.m || col0 >= p.n) return;

  float acc[TM][TNC];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    [[unroll]] for (uint j = 0; j < TNC; ++j) acc[i][j] = 0.0;

  // Rows and columns past the end are clamped for loading (their results are never stored): along a row of a
  // K-major operand to its last whole vec4 of the product's own columns, not of the leading dimension, so that an
  // operand may be some columns of a wider map (the grouped first convolutions' outputs, net/network_buffers.h).
  const uint last_row4 = ((p.m + 3) & ~3u) - 4, last_col4 = ((p.n + 3) & ~3u) - 4;
  uint rows[TM];
  [[unroll]] for (uint i = 0; i < TM; ++i) rows[i] = min(row0 + i, p.m - 1);

  for (uint k0 = 0; k0 < K; k0 += 4) {
    float a[TM][4];
    vec4 b[4][TN4];
#if defined(OP_NN) || defined(OP_NT)
    [[unroll]] for (uint i = 0; i < TM; ++i) {
      vec4 v = a4((p.a_off + rows[i] * p.lda + k0) / 4);
      a[i][0] = v.x; a[i][1] = v.y; a[i][2] = v.z; a[i][3] = v.w;
    }
#else  // OP_TN: A is K×M, contiguous along m
    [[unroll]] for (uint kk = 0; kk < 4; ++kk) {
      uint kr = min(k0 + kk, K - 1);
      [[unroll]] for (uint i = 0; i < TM; i += 4) {
        vec4 v = a4((p.a_off + kr * p.lda + min(row0 + i, last_row4)) / 4);
        a[i][kk] = v.x; a[i + 1][kk] = v.y; a[i + 2][kk] = v.z; a[i + 3][kk] = v.w;
      }
    }
#endif
#if defined(OP_NN) || defined(OP_TN)
    [[unroll]] for (uint kk = 0; kk < 4; ++kk) {
      uint kr = min(k0 + kk, K - 1);
      [[unroll]] for (uint j = 0; j < TN4; ++j)
        b[kk][j] = b4((p.b_off + kr * p.ldb + min(col0 + 4 * j, last_col4)) / 4);
    }
#else  // OP_NT: B is N×K, contiguous along k
    [[unroll]] for (uint j = 0; j < TN4; ++j) {
      vec4 col[4];
      [[unroll]] for (uint jj = 0; jj < 4; ++jj) col[jj] = b4((p.b_off + min(col0 + 4 * j + jj, p.n - 1) * p.ldb + k0) / 4);
      b[0][j] = vec4(col[0].x, col[1].x, col[2].x, col[3].x);
      b[1][j] = vec4(col[0].y, col[1].y, col[2].y, col[3].y);
      b[2][j] = vec4(col[0].z, col[1].z, col[2].z, col[3].z);
      b[3][j] = vec4(col[0].w, col[1].w, col[2].w, col[3].w);
    }
#endif
    // The tail of K: k's past the end contribute zero, whatever the padding holds, so both operands are masked.
    if (k0 + 4 > K) {
      [[unroll]] for (uint kk = 0; kk < 4; ++kk)
        if (k0 + kk >= K) {
          [[unroll]] for (uint i = 0; i < TM; ++i) a[i][kk] = 0.0;
          [[unroll]] for (uint j = 0; j < TN4; ++j) b[kk][j] = vec4(0.0);
        }
    }
    // k innermost: each accumulator (most live on the stack for big tiles) is loaded and stored once per 4 FMAs.
    [[unroll]] for (uint i = 0; i < TM; ++i)
      [[unroll]] for (uint j = 0; j < TN4; ++j) {
        vec4 r = vec4(acc[i][4 * j], acc[i][4 * j + 1], acc[i][4 * j + 2], acc[i][4 * j + 3]);
        [[unroll]] for (uint kk = 0; kk < 4; ++kk) r = fma(vec4(a[i][kk]), b[kk][j], r);
        acc[i][4 * j] = r.x; acc[i][4 * j + 1] = r.y; acc[i][4 * j + 2] = r.z; acc[i][4 * j + 3] = r.w;
      }
  }

  // Per-column vectors, loaded once per tile: storage-buffer loads are lane loops on lavapipe.
  float bias_col[TNC], scale[TNC], shift[TNC];
  [[unroll]] for (uint j = 0; j < TNC; ++j) {
    const uint col = min(col0 + j, p.n - 1);
    if (BIAS) bias_col[j] = bias[p.bias_off + col];
    if (AFFINE) {
      scale[j] = affine[p.scale_off + col];
      shift[j] = affine[p.shift_off + col];
    }
  }
  // C four columns at a time: with WHOLE_VEC4 every group of four is inside the product and one store writes it
  // (a storage-buffer store is a lane loop on lavapipe, whatever its width).
  [[unroll]] for (uint i = 0; i < TM; ++i) {
    const uint row = row0 + i;
    if (row >= p.m) break;
    [[unroll]] for (uint j = 0; j < TN4; ++j) {
      const uint col = col0 + 4 * j, at = p.c_off + row * p.ldc + col;
      if (col >= p.n) break;
      vec4 v = vec4(acc[i][4 * j], acc[i][4 * j + 1], acc[i][4 * j + 2], acc[i][4 * j + 3]);
      if (BIAS) v += vec4(bias_col[4 * j], bias_col[4 * j + 1], bias_col[4 * j + 2], bias_col[4 * j + 3]);
      if (WHOLE_VEC4) {
        if (ACCUMULATE) v += c4[at / 4];
      } else if (ACCUMULATE) {
        [[unroll]] for (uint jj = 0; jj < 4; ++jj)
          if (col + jj < p.n) v[jj] += c4[(at + jj) / 4][(at + jj) % 4];
      }
      if (RELU) v = max(v, vec4(0.0));
      if (AFFINE) {
        v = v * vec4(scale[4 * j], scale[4 * j + 1], scale[4 * j + 2], scale[4 * j + 3]) +
            vec4(shift[4 * j], shift[4 * j + 1], shift[4 * j + 2], shift[4 * j + 3]);
      }
      if (WHOLE_VEC4) {
        c4[at / 4] = v;
      } else {
        [[unroll]] for (uint jj = 0; jj < 4; ++jj)
          if (col + jj < p.n) c4[(at + jj) / 4][(at + jj) % 4] = v[jj];
      }
    }
  }
}
