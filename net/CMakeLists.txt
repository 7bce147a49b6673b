# SPP-Net on the runtime: Vulkan + header-only Eigen, never OpenCV or Embree (the lean engine).
# synth/scene.h is included for its plain data types only (header-only): sppnet_synth is never linked here.
add_library(sppnet_net STATIC
  gemm_types.cpp gemm.cpp model_config.cpp spp_shapes.cpp parameters.cpp grid_encoder.cpp
  elementwise.cpp spp_pool.cpp batchnorm.cpp pose_loss.cpp empty_cells.cpp network.cpp predictor.cpp
  checkpoint.cpp trainer.cpp)
target_link_libraries(sppnet_net PUBLIC sppnet_runtime Eigen3::Eigen PRIVATE ZLIB::ZLIB)  # zlib: checkpoint CRC-32
