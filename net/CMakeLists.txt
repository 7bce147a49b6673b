# SPP-Net on the runtime: Vulkan + header-only Eigen, never OpenCV or Embree (the lean engine).
# From synth/ it uses only the core (synth/core: scene types, conventions, the checked-file framing, atomic writes;
# Eigen and zlib): file formats, databases, OpenCV and Embree are never linked here (tests/layering checks it).
add_library(sppnet_net STATIC
  gemm_types.cpp gemm.cpp model_config.cpp spp_shapes.cpp parameters.cpp grid_encoder.cpp
  elementwise.cpp adam.cpp spp_pool.cpp batchnorm.cpp pose_loss.cpp empty_cells.cpp network_buffers.cpp
  network_recorder.cpp network.cpp predictor.cpp view_source.cpp
  checkpoint.cpp trainer.cpp pose_frame.cpp descriptor_standardisation.cpp distributed/communicator.cpp distributed/batch_moments.cpp
  distributed/step_exchange.cpp distributed/rank_agreement.cpp)
target_link_libraries(sppnet_net PUBLIC sppnet_runtime sppnet_core Eigen3::Eigen)

# Which ranks a binary runs as (net/distributed/communicator.h: world()): object libraries, so exactly one
# definition is linked into each binary. With MPI: MPI's ranks under mpirun; without: always one process.
add_library(sppnet_world_single OBJECT distributed/world_single.cpp)
if(SPPNET_HAVE_MPI)
  add_library(sppnet_world_mpi OBJECT distributed/world_mpi.cpp distributed/mpi_communicator.cpp)
  target_link_libraries(sppnet_world_mpi PUBLIC MPI::MPI_CXX)
  add_library(sppnet_world ALIAS sppnet_world_mpi)
else()
  add_library(sppnet_world ALIAS sppnet_world_single)
endif()
