#version 450
// One Adam step (torch.optim.Adam semantics, L2 weight decay added to the gradient, bias-corrected moments) over
// a flat parameter array. The step counter and learning rate come from a buffer so a replayed training step
// advances them without re-recording. CPU twin: net/reference/adam.h.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer W { float w[]; };
layout(std430, binding = 1) readonly buffer G { float g[]; };
layout(std430, binding = 2) buffer M { float m[]; };
layout(std430, binding = 3) buffer V { float v[]; };
layout(std430, binding = 4) readonly buffer Step { uint step; float lr; } state;
layout(push_constant) uniform Push { uint n; float beta1, beta2, eps, weight_decay; } pc;

void main() {
  uint i = flat_invocation();
  if (i >= pc.n) return;
  float grad = g[i] + pc.weight_decay * w[i];
  float mi = pc.beta1 * m[i] + (1.0 - pc.beta1) * grad;
  float vi = pc.beta2 * v[i] + (1.0 - pc.beta2) * grad * grad;
  m[i] = mi;
  v[i] = vi;
  float t = float(state.step);
  float mhat = mi / (1.0 - pow(pc.beta1, t));
  float vhat = vi / (1.0 - pow(pc.beta2, t));
  w[i] -= state.lr * mhat / (sqrt(vhat) + pc.eps);
}
