sppnet_gtest(test_gemm test_gemm.cpp LIBS sppnet_net)
sppnet_gtest(test_model_config test_model_config.cpp LIBS sppnet_net)
# The CPU twins (net/reference/): no Vulkan involved, but the same helper keeps every test binary alike.
sppnet_gtest(test_reference
  test_reference_relu.cpp test_reference_batchnorm.cpp test_reference_spp_pool.cpp test_reference_dropout.cpp
  test_reference_pose_loss.cpp test_reference_adam.cpp
  LIBS sppnet_net)
sppnet_gtest(test_elementwise test_elementwise.cpp LIBS sppnet_net)
sppnet_gtest(test_spp_pool test_spp_pool.cpp LIBS sppnet_net)
sppnet_gtest(test_batchnorm test_batchnorm.cpp LIBS sppnet_net)
sppnet_gtest(test_pose_loss test_pose_loss.cpp LIBS sppnet_net)
sppnet_gtest(test_network test_network.cpp LIBS sppnet_net)
sppnet_gtest(test_empty_cells test_empty_cells.cpp LIBS sppnet_net)
sppnet_gtest(test_predictor test_predictor.cpp LIBS sppnet_net)
sppnet_gtest(test_grid_encoder test_grid_encoder.cpp LIBS sppnet_net)
sppnet_gtest(test_checkpoint test_checkpoint.cpp LIBS sppnet_net ZLIB::ZLIB)
sppnet_gtest(test_trainer test_trainer.cpp LIBS sppnet_net)
