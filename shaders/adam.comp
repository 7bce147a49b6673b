#version 450
// One Adam step (torch.optim.Adam semantics, L2 weight decay added to the gradient, bias-corrected moments) over
// a flat parameter array. The step counter and learning rate come from a buffer so a replayed training step
// advances them without re-recording. CPU twin: net/reference/adam.h.
//
// Each invocation updates ELEMENTS_PER_INVOCATION elements, 64 apart (neighbouring invocations touch neighbouring
// elements, for coalescing on GPUs and whole-vector loads on lavapipe): lavapipe pays a fixed cost per workgroup,
// and one element per invocation made a 1.5 M-parameter step cost ~75 ms, most of it that overhead.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
const uint ELEMENTS_PER_INVOCATION = 16;  // net/elementwise.cpp dispatches n / 16 invocations
layout(std430, binding = 0) buffer W { float w[]; };
layout(std430, binding = 1) readonly buffer G { float g[]; };
layout(std430, binding = 2) buffer M { float m[]; };
layout(std430, binding = 3) buffer V { float v[]; };
layout(std430, binding = 4) readonly buffer Step { uint step; float lr; } state;
layout(push_constant) uniform Push { uint n; float beta1, beta2, eps, weight_decay; } pc;

void main() {
  const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  const uint first = group * (gl_WorkGroupSize.x * ELEMENTS_PER_INVOCATION) + gl_LocalInvocationID.x;
  const float t = float(state.step);
  const float correction1 = 1.0 - pow(pc.beta1, t), correction2 = 1.0 - pow(pc.beta2, t);
  const float lr = state.lr;
  [[unroll]] for (uint k = 0; k < ELEMENTS_PER_INVOCATION; ++k) {
    const uint i = first + k * gl_WorkGroupSize.x;
    if (i >= pc.n) return;
    float grad = g[i] + pc.weight_decay * w[i];
    float mi = pc.beta1 * m[i] + (1.0 - pc.beta1) * grad;
    float vi = pc.beta2 * v[i] + (1.0 - pc.beta2) * grad * grad;
    m[i] = mi;
    v[i] = vi;
    float mhat = mi / correction1;
    float vhat = vi / correction2;
    w[i] -= lr * mhat / (sqrt(vhat) + pc.eps);
  }
}
