#version 450
// BatchNorm1d over the rows of a channels-last map (rows × ch, row stride ld % 4 == 0), PyTorch semantics, in
// deterministic two-level reductions (row chunks, then chunks) — no float atomics, so a seed reproduces a run.
// With WEIGHTED, row r stands for weight[r] identical rows (an empty grid cell computed once). CPU twin:
// net/reference/batchnorm.h. Variants (one -D each):
//   BN_STATS_PARTIAL   per (chunk, 4 channels): W = Σw, chunk mean, M2 = Σ w (x − mean)²   (one pass: Welford's)
//   BN_STATS_FINAL     per channel: Chan's combination of the chunks → mean, invstd; running stats (momentum)
//   BN_STATS_LOCAL     per channel: the same combination → (W, mean, M2) of these rows as one chunk of the
//                      partial layout in `out`, for a data-parallel rank to exchange (then BN_STATS_FINAL over the
//                      one chunk of the combined moments)
//   BN_APPLY           per (128 rows, 4 channels): y = γ (x − mean) invstd + β   (INFER: the running statistics)
//   BN_GRAD_PARTIAL    per (chunk, 4 channels): Σ dy, Σ dy·x̂
//   BN_GRAD_FINAL      per channel: dβ = Σ dy, dγ = Σ dy·x̂ over the chunks
//   BN_GRAD_APPLY      per (128 rows, 4 channels): dx = γ invstd / N · (N dy − w dβ − w x̂ dγ) [· (x > 0)]; with
//                      BIAS_SUMS also Σ dx over its rows, a partial sum per (block of 128 rows, 4 channels)
//   BN_BIAS_FINAL      per channel: Σ over the blocks of those sums → dbeta[dbias_off + c]: the gradient of the bias
//                      of the linear layer whose ReLU output x is (each row of dx already stands for its weight's
//                      rows), without a product over dx
//   BN_INFER_AFFINE    per statistics entry i < rows, of every layer at once (entry i's γ and β are
//                      params[table[i]]): the inference map as scale = γ / √(running var + ε), shift = β − mean·scale,
//                      written to out[i] and out[shift_base + i] (shift_base in chunk_base), for the GEMM epilogue
// With WIDE_STORES as well (BN_APPLY, BN_GRAD_APPLY; needs shaderInt64 and ld % 8 == 0): each invocation takes two
// channel groups and stores both as one 32-byte u64vec4.
#extension GL_GOOGLE_include_directive : require
#if defined(WIDE_STORES)
#extension GL_ARB_gpu_shader_int64 : require
#endif
#include "common.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const bool WEIGHTED = false;
layout(constant_id = 1) const bool INFER = false;
layout(constant_id = 2) const uint CHUNK = 256;  // rows per partial reduction
layout(constant_id = 3) const bool RELU_MASK = false;  // GRAD_APPLY: x is a ReLU output; dx = 0 where x = 0
layout(constant_id = 4) const bool BIAS_SUMS = false;  // GRAD_APPLY: partial sums of dx (BN_BIAS_FINAL)
const uint ROWS_PER_INVOCATION = 128;  // APPLY variants: per-channel values are loaded once for this many rows

// A map too large for one buffer is split into parts (sub-batches of whole views); each part's partial sums go to
// chunks [chunk_base, chunk_base + chunks) of the partial arrays, and the FINAL variants combine all total_chunks.
// γ, β, their gradients and the statistics sit at offsets in larger flat buffers (the model's parameters).
layout(push_constant) uniform Push {
  uint rows, ch, ld, chunks;          // this part: rows, channels, row stride, its row chunks
  uint chunk_base, total_chunks;
  float eps, momentum, total;         // total: N = Σ weights over all parts (= all rows when not weighted)
  uint gamma_off, beta_off, dgamma_off, dbeta_off, stat_off;
  uint dbias_off;                     // BIAS_FINAL: where the bias gradient goes in the dbeta buffer
} p;

// Binding plan shared by all variants (unused ones are simply not declared by a variant):
// 0 x (texels) | 1 weight (texels) | 2 gamma | 3 beta | 4 mean | 5 invstd | 6 running_mean | 7 running_var
// 8 partial sums (three arrays of chunks × ld/4 vec4, back to back) | 9 out (y or dx) | 10 dy (texels)
// 11 dgamma | 12 dbeta
layout(binding = 0, rgba32f) uniform readonly imageBuffer x4;
// Row weights, four per texel (a gather, not a lane loop).
layout(binding = 1, rgba32f) uniform readonly imageBuffer weight4;
layout(std430, binding = 2) readonly buffer Gamma { float gamma[]; };
layout(std430, binding = 3) readonly buffer Beta { float beta[]; };
layout(std430, binding = 4) buffer Mean { float mean_[]; };
layout(std430, binding = 5) buffer Invstd { float invstd_[]; };
layout(std430, binding = 6) buffer RunMean { float run_mean[]; };
layout(std430, binding = 7) buffer RunVar { float run_var[]; };
#if defined(BN_INFER_AFFINE)
layout(std430, binding = 8) readonly buffer Table { uvec2 table[]; };  // (γ, β) positions in the parameters
#else
layout(std430, binding = 8) buffer Partial { vec4 part[]; };
#endif
#if defined(WIDE_STORES)
// llvmpipe runs a storage-buffer store as a loop over the lanes whatever its width, so four 64-bit words (two vec4)
// cost what one vec4 does (BENCHMARKS.md: the passes a sixth to a third faster).
layout(std430, binding = 9) writeonly buffer Out { u64vec4 out8[]; };
#else
layout(std430, binding = 9) writeonly buffer Out { vec4 out4[]; };
#endif
layout(binding = 10, rgba32f) uniform readonly imageBuffer dy4;
layout(std430, binding = 11) buffer DGamma { float dgamma[]; };
layout(std430, binding = 12) buffer DBeta { float dbeta[]; };
#define part_a(i) part[(i)]
#define part_b(i) part[p.total_chunks * (p.ld / 4) + (i)]
#define part_c(i) part[2 * p.total_chunks * (p.ld / 4) + (i)]

// The weights of rows r .. r + 3 (r a multiple of 4): one texel load for four rows (a load gathers lane by lane on
// lavapipe, dearer than the arithmetic it feeds). Texels are read with imageLoad from storage texel buffers, which
// llvmpipe runs a little faster here than texelFetch from uniform ones (BENCHMARKS.md); writes stay storage-buffer
// stores, which it runs faster than imageStore.
vec4 row_weights(uint r) { return WEIGHTED ? imageLoad(weight4, int(r / 4)) : vec4(1.0); }
vec4 load4(uint r, uint g) { return imageLoad(x4, int(r * (p.ld / 4) + g)); }
#if defined(BN_APPLY) || defined(BN_GRAD_APPLY)
#if defined(WIDE_STORES)
const uint G = 2;  // vec4 channel groups per invocation
// v[0], v[1] to vec4 slots at and at + 1 (at even: ld % 8 == 0), as one store; little-endian, like the floats.
void store_groups(uint at, vec4 v[G]) {
  const uvec4 a = floatBitsToUint(v[0]), b = floatBitsToUint(v[1]);
  out8[at / 2] = u64vec4(packUint2x32(a.xy), packUint2x32(a.zw), packUint2x32(b.xy), packUint2x32(b.zw));
}
#else
const uint G = 1;
void store_groups(uint at, vec4 v[G]) { out4[at] = v[0]; }
#endif
#endif
vec4 param4(uint g, bool is_gamma) {  // γ or β of channels 4g..4g+3 (past ch: unused lanes of the vec4)
  vec4 v;
  for (uint k = 0; k < 4; ++k) {
    uint c = min(4 * g + k, p.ch - 1);
    v[k] = is_gamma ? gamma[p.gamma_off + c] : beta[p.beta_off + c];
  }
  return v;
}
vec4 stat4(uint g, bool is_mean) {
  vec4 v;
  for (uint k = 0; k < 4; ++k) {
    uint c = min(4 * g + k, p.ch - 1);
    uint at = p.stat_off + c;
    if (INFER) v[k] = is_mean ? run_mean[at] : inversesqrt(run_var[at] + p.eps);
    else v[k] = is_mean ? mean_[at] : invstd_[at];
  }
  return v;
}

void main() {
  const uint groups = p.ld / 4;
#if defined(BN_STATS_PARTIAL) || defined(BN_GRAD_PARTIAL)
  const uint id = flat_invocation(), g = id % groups, local = id / groups, chunk = p.chunk_base + local;
  if (local >= p.chunks) return;
  const uint r0 = local * CHUNK, r1 = min(p.rows, r0 + CHUNK);
#if defined(BN_STATS_PARTIAL)
  // One pass (West's weighted update of Welford's): each row fetched once. Rows of weight 0 change nothing.
  float w = 0.0;
  vec4 m = vec4(0.0), m2 = vec4(0.0);
  for (uint r4 = r0; r4 < r1; r4 += 4) {
    const vec4 wr = row_weights(r4);
    [[unroll]] for (uint q = 0; q < 4; ++q) {
      if (r4 + q < r1 && wr[q] > 0.0) {
        const vec4 x = load4(r4 + q, g), d = x - m;
        w += wr[q];
        m += d * (wr[q] / w);
        m2 += wr[q] * d * (x - m);
      }
    }
  }
  part_a(chunk * groups + g) = vec4(w);
  part_b(chunk * groups + g) = m;
  part_c(chunk * groups + g) = m2;
#else
  vec4 m = stat4(g, true), is = stat4(g, false), db = vec4(0.0), dg = vec4(0.0);
  for (uint r = r0; r < r1; ++r) {
    vec4 dy = imageLoad(dy4, int(r * groups + g));
    db += dy;
    dg += dy * (load4(r, g) - m) * is;
  }
  part_a(chunk * groups + g) = db;
  part_b(chunk * groups + g) = dg;
#endif
#elif defined(BN_STATS_FINAL) || defined(BN_STATS_LOCAL) || defined(BN_GRAD_FINAL) || defined(BN_BIAS_FINAL)
  const uint c = flat_invocation();
  if (c >= p.ch) return;
  const uint g = c / 4, k = c % 4;
#if defined(BN_STATS_FINAL) || defined(BN_STATS_LOCAL)
  float n = 0.0, m = 0.0, m2 = 0.0;
  for (uint i = 0; i < p.total_chunks; ++i) {  // Chan et al.: merge (n, m, m2) with the next chunk's
    float nb = part_a(i * groups + g)[k], mb = part_b(i * groups + g)[k], m2b = part_c(i * groups + g)[k];
    if (nb == 0.0) continue;
    float nab = n + nb, delta = mb - m;
    m += delta * (nb / nab);
    m2 += m2b + delta * delta * (n * nb / nab);
    n = nab;
  }
#if defined(BN_STATS_LOCAL)
  out4[g][k] = n;
  out4[groups + g][k] = m;
  out4[2 * groups + g][k] = m2;
#else
  float var = n > 0.0 ? m2 / n : 0.0;
  const uint at = p.stat_off + c;
  mean_[at] = m;
  invstd_[at] = inversesqrt(var + p.eps);
  float unbiased = n > 1.0 ? m2 / (n - 1.0) : var;
  run_mean[at] = (1.0 - p.momentum) * run_mean[at] + p.momentum * m;
  run_var[at] = (1.0 - p.momentum) * run_var[at] + p.momentum * unbiased;
#endif
#elif defined(BN_BIAS_FINAL)
  float sum = 0.0;
  for (uint i = 0; i < p.total_chunks; ++i) sum += part_a(i * groups + g)[k];  // blocks in order: deterministic
  dbeta[p.dbias_off + c] = sum;
#else
  float db = 0.0, dg = 0.0;
  for (uint i = 0; i < p.total_chunks; ++i) {
    db += part_a(i * groups + g)[k];
    dg += part_b(i * groups + g)[k];
  }
  dbeta[p.dbeta_off + c] = db;
  dgamma[p.dgamma_off + c] = dg;
#endif
#elif defined(BN_INFER_AFFINE)
  const uint i = flat_invocation();
  if (i >= p.rows) return;
  const uvec2 at = table[i];
  const float s = gamma[at.x] * inversesqrt(run_var[i] + p.eps);
  const uint shift_at = p.chunk_base + i;
  out4[i / 4][i % 4] = s;
  out4[shift_at / 4][shift_at % 4] = beta[at.y] - run_mean[i] * s;
#else  // BN_APPLY, BN_GRAD_APPLY
  // Per-channel values are storage-buffer loads (a loop over the lanes each on lavapipe): load them once and
  // apply them to a block of rows, G channel groups at a time.
  const uint group_blocks = groups / G;  // WIDE_STORES: groups is even
  const uint id = flat_invocation(), g0 = (id % group_blocks) * G, r0 = (id / group_blocks) * ROWS_PER_INVOCATION;
  if (r0 >= p.rows) return;
  const uint r1 = min(p.rows, r0 + ROWS_PER_INVOCATION);
  vec4 m[G], is[G], gam[G];
  [[unroll]] for (uint j = 0; j < G; ++j)
    m[j] = stat4(g0 + j, true), is[j] = stat4(g0 + j, false), gam[j] = param4(g0 + j, true);
#if defined(BN_APPLY)
  vec4 scale[G], shift[G];
  [[unroll]] for (uint j = 0; j < G; ++j) scale[j] = gam[j] * is[j], shift[j] = param4(g0 + j, false) - m[j] * scale[j];
  for (uint r = r0; r < r1; ++r) {
    vec4 y[G];
    [[unroll]] for (uint j = 0; j < G; ++j) y[j] = load4(r, g0 + j) * scale[j] + shift[j];
    store_groups(r * groups + g0, y);
  }
#else
  vec4 db[G], dg[G], coef[G];
  [[unroll]] for (uint j = 0; j < G; ++j) {
    for (uint k = 0; k < 4; ++k) {
      uint c = min(4 * (g0 + j) + k, p.ch - 1);
      db[j][k] = dbeta[p.dbeta_off + c];
      dg[j][k] = dgamma[p.dgamma_off + c];
    }
    coef[j] = gam[j] * is[j] / p.total;
  }
  vec4 sum[G];
  [[unroll]] for (uint j = 0; j < G; ++j) sum[j] = vec4(0.0);
  for (uint r4 = r0; r4 < r1; r4 += 4) {
    const vec4 wr = row_weights(r4);
    [[unroll]] for (uint q = 0; q < 4; ++q) {
      const uint r = r4 + q;
      if (r < r1) {
        vec4 dx[G];
        [[unroll]] for (uint j = 0; j < G; ++j) {
          vec4 x = load4(r, g0 + j), dy = imageLoad(dy4, int(r * groups + g0 + j));
          dx[j] = coef[j] * (p.total * dy - wr[q] * db[j] - wr[q] * (x - m[j]) * is[j] * dg[j]);
          if (RELU_MASK) dx[j] = mix(vec4(0.0), dx[j], greaterThan(x, vec4(0.0)));
          sum[j] += dx[j];
        }
        store_groups(r * groups + g0, dx);
      }
    }
  }
  // This part's blocks start at chunk_base among every part's (BN_BIAS_FINAL sums them all).
  if (BIAS_SUMS)
    [[unroll]] for (uint j = 0; j < G; ++j) part[(p.chunk_base + id / group_blocks) * groups + g0 + j] = sum[j];
#endif
#endif
}
