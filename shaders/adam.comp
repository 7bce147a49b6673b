#version 450
// One Adam step (torch.optim.Adam semantics, L2 weight decay added to the gradient, bias-corrected moments) over
// a flat parameter array. The step counter and learning rate come from a buffer so a replayed training step
// advances them without re-recording. CPU twin: net/reference/adam.h.
//
// Each invocation updates UNITS units, 64 apart (neighbouring invocations touch neighbouring units, for
// coalescing on GPUs and whole-vector loads on lavapipe): lavapipe pays a fixed cost per workgroup, and one element
// per invocation made a 1.5 M-parameter step cost ~75 ms, most of it that overhead. With VEC4 a unit is four
// elements, loaded and stored as one vec4: on lavapipe every storage-buffer access is a loop over the lanes, so
// four elements per access take a quarter of the loops. The host runs the first 4·⌊n/4⌋ elements so and the rest
// (fewer than four) as single elements from `first` on (net/adam.cpp).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 64) in;
layout(constant_id = 0) const bool VEC4 = false;
const uint UNITS = VEC4 ? 4 : 16;  // net/adam.cpp dispatches a quarter or a sixteenth of the units as invocations
layout(std430, binding = 0) buffer W { vec4 w[]; };  // element i at [i / 4][i % 4]
layout(std430, binding = 1) readonly buffer G { vec4 g[]; };
layout(std430, binding = 2) buffer M { vec4 m[]; };
layout(std430, binding = 3) buffer V { vec4 v[]; };
layout(std430, binding = 4) readonly buffer Step { uint step; float lr; } state;
layout(push_constant) uniform Push { uint units, first; float beta1, beta2, eps, weight_decay; } pc;

// One Adam update of up to four elements at once (moments in and out).
vec4 update(vec4 wi, vec4 grad, inout vec4 mi, inout vec4 vi, float correction1, float correction2, float lr) {
  grad += pc.weight_decay * wi;
  mi = pc.beta1 * mi + (1.0 - pc.beta1) * grad;
  vi = pc.beta2 * vi + (1.0 - pc.beta2) * grad * grad;
  const vec4 mhat = mi / correction1, vhat = vi / correction2;
  return wi - lr * mhat / (sqrt(vhat) + pc.eps);
}

void main() {
  const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  const uint first = group * (gl_WorkGroupSize.x * UNITS) + gl_LocalInvocationID.x;
  const float t = float(state.step);
  const float correction1 = 1.0 - pow(pc.beta1, t), correction2 = 1.0 - pow(pc.beta2, t);
  const float lr = state.lr;
  [[unroll]] for (uint k = 0; k < UNITS; ++k) {
    const uint u = first + k * gl_WorkGroupSize.x;
    if (u < pc.units) {  // a guard, not a return: on lavapipe a return masks every later write
      if (VEC4) {
        vec4 mi = m[u], vi = v[u];
        w[u] = update(w[u], g[u], mi, vi, correction1, correction2, lr);
        m[u] = mi;
        v[u] = vi;
      } else {
        const uint i = pc.first + u, q = i / 4, c = i % 4;
        vec4 mi = vec4(m[q][c]), vi = vec4(v[q][c]);
        w[q][c] = update(vec4(w[q][c]), vec4(g[q][c]), mi, vi, correction1, correction2, lr).x;
        m[q][c] = mi.x;
        v[q][c] = vi.x;
      }
    }
  }
}
