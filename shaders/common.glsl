// Shared declarations for every sppnet kernel.
#extension GL_EXT_control_flow_attributes : enable

// The flat index of this invocation in a 1-D problem dispatched as a 2-D grid of workgroups (a dispatch may have
// at most 65535 workgroups per dimension; runtime/recording.h's groups_for() spreads larger ones over y).
uint flat_invocation() {
  return gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
}
