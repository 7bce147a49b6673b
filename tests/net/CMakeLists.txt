sppnet_gtest(test_gemm test_gemm.cpp LIBS sppnet_net)
sppnet_gtest(test_model_config test_model_config.cpp test_parameter_layout.cpp LIBS sppnet_net)
# The CPU twins (net/reference/): no Vulkan involved, but the same helper keeps every test binary alike.
sppnet_gtest(test_reference
  test_reference_relu.cpp test_reference_batchnorm.cpp test_reference_spp_pool.cpp test_reference_dropout.cpp
  test_reference_pose_loss.cpp test_reference_adam.cpp
  LIBS sppnet_net)
sppnet_gtest(test_elementwise test_elementwise.cpp LIBS sppnet_net)
sppnet_gtest(test_adam test_adam.cpp LIBS sppnet_net)
sppnet_gtest(test_spp_pool test_spp_pool.cpp LIBS sppnet_net)
sppnet_gtest(test_batchnorm test_batchnorm.cpp LIBS sppnet_net)
sppnet_gtest(test_pose_loss test_pose_loss.cpp LIBS sppnet_net)
sppnet_gtest(test_network test_network.cpp ${PROJECT_SOURCE_DIR}/net/reference/network_reference.cpp LIBS sppnet_net)
# The whole network against its double-precision reference (test code, so it stays out of the engine) and the
# PyTorch fixture in fixtures/.
sppnet_gtest(test_network_reference test_network_reference.cpp ${PROJECT_SOURCE_DIR}/net/reference/network_reference.cpp
  LIBS sppnet_net nlohmann_json::nlohmann_json)
target_compile_definitions(test_network_reference PRIVATE SPPNET_NET_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
# The same comparison through staging buffers, the path of a discrete GPU without resizable BAR (lavapipe maps).
add_test(NAME NetworkMatchesReference.ThroughStagingBuffers
  COMMAND test_network_reference --gtest_filter=NetworkMatchesReference.*)
set_tests_properties(NetworkMatchesReference.ThroughStagingBuffers
  PROPERTIES ENVIRONMENT "SPPNET_VALIDATION=1;SPPNET_FORCE_STAGING=1")
# The same comparison against a fixture PyTorch writes now (skipped without python3-torch): the committed one must
# still be what scripts/torch_reference.py computes.
add_test(NAME NetworkMatchesReference.AgainstLivePyTorch COMMAND sh -c
  "/usr/bin/python3 -c 'import torch' 2>/dev/null || exit 77; /usr/bin/python3 \"$0\" -o \"$1\" && SPPNET_NETWORK_FIXTURE=\"$1\" exec \"$2\" --gtest_filter=NetworkMatchesReference.FixedBatchFromPyTorch"
  ${PROJECT_SOURCE_DIR}/scripts/make_network_fixture.py ${CMAKE_CURRENT_BINARY_DIR}/network_fixture_live.json
  $<TARGET_FILE:test_network_reference>)
set_tests_properties(NetworkMatchesReference.AgainstLivePyTorch PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT "SPPNET_VALIDATION=1" PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] 1 test")
sppnet_gtest(test_empty_cells test_empty_cells.cpp LIBS sppnet_net)
sppnet_gtest(test_predictor test_predictor.cpp LIBS sppnet_net)
sppnet_gtest(test_grid_encoder test_grid_encoder.cpp test_descriptor_standardisation.cpp LIBS sppnet_net)
sppnet_gtest(test_checkpoint test_checkpoint.cpp LIBS sppnet_net ZLIB::ZLIB)
target_compile_definitions(test_checkpoint PRIVATE SPPNET_NET_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
sppnet_gtest(test_trainer test_trainer.cpp LIBS sppnet_net)
sppnet_gtest(test_trainer_checkpoints test_trainer_checkpoints.cpp LIBS sppnet_net)
sppnet_gtest(test_view_source test_view_source.cpp LIBS sppnet_net)
sppnet_gtest(test_trainer_axes test_trainer_axes.cpp LIBS sppnet_net)
# Data-parallel training: the test starts this binary under mpirun -np 2 (skipped without MPI or mpirun).
sppnet_gtest(test_data_parallel test_data_parallel.cpp LIBS sppnet_net sppnet_world)
target_compile_definitions(test_data_parallel PRIVATE
  SPPNET_MPIRUN="$<$<BOOL:${SPPNET_HAVE_MPI}>:${MPIEXEC_EXECUTABLE}>")
