#version 450
// Inverted dropout, forward and backward alike: y = keep(i) ? x / (1 − p) : 0, where keep comes from a
// counter-based hash of (seed, training step, element index), so the backward pass regenerates the forward mask
// instead of storing it, and a replayed command buffer draws a new mask each step. Element i of this dispatch is
// mask index offset + i: a rank of a data-parallel run holding views [first, …) of the global batch passes
// offset = first · row length, so its mask is the one-process mask of those views. Bit-exact with
// net/reference/dropout.h.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) writeonly buffer Y { float y[]; };
layout(std430, binding = 2) readonly buffer Step { uint step; float lr; } state;
layout(push_constant) uniform Push { uint n; uint seed; float p; uint offset; } pc;

uint hash32(uint v) {  // lowbias32
  v ^= v >> 16; v *= 0x7feb352du; v ^= v >> 15; v *= 0x846ca68bu; v ^= v >> 16;
  return v;
}

void main() {
  uint i = flat_invocation();
  if (i >= pc.n) return;
  uint h = hash32((pc.offset + i) * 0x9E3779B1u ^ hash32(pc.seed ^ (state.step * 0x85EBCA77u)));
  float u = float(h >> 8) * (1.0 / 16777216.0);
  y[i] = u >= pc.p ? x[i] / (1.0 - pc.p) : 0.0;
}
