#version 450
// dx = y > 0 ? dy : 0, with y the ReLU's output (dx may alias dy). CPU twin: net/reference/relu.h.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Y { float y[]; };
layout(std430, binding = 1) readonly buffer DY { float dy[]; };
layout(std430, binding = 2) writeonly buffer DX { float dx[]; };
layout(push_constant) uniform Push { uint n; } pc;

void main() {
  uint i = flat_invocation();
  if (i < pc.n) dx[i] = y[i] > 0.0 ? dy[i] : 0.0;
}
