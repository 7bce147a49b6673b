# Every shader variant: sppnet_shader(<name> <source> [DEFINE ...]).
sppnet_shader(gemm_nn gemm.comp OP_NN)
sppnet_shader(gemm_nt gemm.comp OP_NT)
sppnet_shader(gemm_tn gemm.comp OP_TN)
sppnet_shader(selftest_add selftest_add.comp)
sppnet_shader(dropout dropout.comp)
sppnet_shader(adam adam.comp)
sppnet_shader(relu_backward relu_backward.comp)
