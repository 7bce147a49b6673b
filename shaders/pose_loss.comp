#version 450
// Kendall's learned-uncertainty pose loss (SPP-Net eq. 1, as the PyTorch peer computes it) and its gradients, in
// one workgroup: loss = e^{-s_t}·mean‖t_gt − t‖ + s_t + e^{-s_q}·mean‖q_gt − q/‖q‖‖ + s_q. The batch means are
// reduced in a fixed order through shared memory, so a run is repeatable. CPU twin: net/reference/pose_loss.h.
// A rank of a data-parallel run computes its share of a global batch's loss: the means divide by the global
// batch (`total`), and only the rank with `constants` adds s_t + s_q and the 1 of their gradients, so the sums
// over ranks of the loss values and of every gradient are the one-process values.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 256) in;
layout(constant_id = 0) const bool L1 = false;  // sum of |·| instead of the Euclidean norm

// t and q are the head outputs (rows of stride 4: t uses 3 of them); t_gt is batch × 4 (x y z, unused), q_gt
// batch × 4 (w x y z, unit). s holds s_t, s_q at s_off; their gradients go to ds at ds_off.
layout(std430, binding = 0) readonly buffer T { vec4 t[]; };
layout(std430, binding = 1) readonly buffer Q { vec4 q[]; };
layout(std430, binding = 2) readonly buffer TGt { vec4 t_gt[]; };
layout(std430, binding = 3) readonly buffer QGt { vec4 q_gt[]; };
layout(std430, binding = 4) readonly buffer S { float s[]; };
layout(std430, binding = 5) writeonly buffer DT { vec4 dt[]; };
layout(std430, binding = 6) writeonly buffer DQ { vec4 dq[]; };
layout(std430, binding = 7) buffer DS { float ds[]; };
layout(std430, binding = 8) writeonly buffer Loss { float loss[]; };  // loss, t_term, q_term
layout(push_constant) uniform Push { uint batch, s_off, ds_off; float total; uint constants; } p;

shared float sum_t[256];
shared float sum_q[256];

// ‖r‖ and its gradient; the gradient at a zero residual is 0 (a finite subgradient).
float norm_grad(vec4 r, out vec4 g) {
  if (L1) {
    g = sign(r);
    return abs(r.x) + abs(r.y) + abs(r.z) + abs(r.w);
  }
  float n = length(r);
  g = n > 0.0 ? r / n : vec4(0.0);
  return n;
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const float wt = exp(-s[p.s_off]), wq = exp(-s[p.s_off + 1]), inv_b = 1.0 / p.total;
  float acc_t = 0.0, acc_q = 0.0;
  for (uint b = lid; b < p.batch; b += 256) {
    vec4 g;
    vec4 rt = vec4(t[b].xyz - t_gt[b].xyz, 0.0);
    acc_t += norm_grad(rt, g);
    dt[b] = vec4(wt * inv_b * g.xyz, 0.0);

    vec4 qb = q[b];
    float qn = length(qb);
    vec4 qh = qn > 0.0 ? qb / qn : vec4(0.0);  // a zero quaternion has no direction: no gradient
    acc_q += norm_grad(qh - q_gt[b], g);
    dq[b] = qn > 0.0 ? wq * inv_b * (g - qh * dot(qh, g)) / qn : vec4(0.0);
  }
  sum_t[lid] = acc_t;
  sum_q[lid] = acc_q;
  barrier();
  for (uint stride = 128; stride > 0; stride >>= 1) {
    if (lid < stride) {
      sum_t[lid] += sum_t[lid + stride];
      sum_q[lid] += sum_q[lid + stride];
    }
    barrier();
  }
  if (lid == 0) {
    float t_term = sum_t[0] * inv_b, q_term = sum_q[0] * inv_b;
    const float one = p.constants != 0u ? 1.0 : 0.0;
    loss[0] = wt * t_term + wq * q_term + one * (s[p.s_off] + s[p.s_off + 1]);
    loss[1] = t_term;
    loss[2] = q_term;
    ds[p.ds_off] = one - wt * t_term;
    ds[p.ds_off + 1] = one - wq * q_term;
  }
}
