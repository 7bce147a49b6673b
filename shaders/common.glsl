// Shared declarations for every sppnet kernel.
#extension GL_EXT_control_flow_attributes : enable
