sppnet_gtest(test_gemm test_gemm.cpp LIBS sppnet_net)
sppnet_gtest(test_model_config test_model_config.cpp LIBS sppnet_net)
