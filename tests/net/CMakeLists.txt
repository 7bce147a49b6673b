sppnet_gtest(test_gemm test_gemm.cpp LIBS sppnet_net)
