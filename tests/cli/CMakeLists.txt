# End-to-end: the command line as a user runs it.
add_test(NAME cli_devices COMMAND sppnet devices)
add_test(NAME cli_selfcheck COMMAND sppnet selfcheck)
add_test(NAME cli_bench_gemm_json COMMAND sppnet bench gemm --json --batch 2 --reps 1 --only conv0/1)
set_tests_properties(cli_bench_gemm_json PROPERTIES PASS_REGULAR_EXPRESSION "\"weighted_ratio\"")
# A tiny network, half-empty grids: throughput, parameters, the dense reference's speed-up and per-layer times
# (JSON keys come sorted).
add_test(NAME cli_bench_train_json
  COMMAND sppnet bench train --json --batch 2 --steps 1 --fill 0.5 --width 0.0625 --no-peer)
set_tests_properties(cli_bench_train_json PROPERTIES PASS_REGULAR_EXPRESSION
  "\"layer_ms\"[^~]*\"conv[*]/1\"[^~]*\"params\": 217737[^~]*\"samples_per_s\"[^~]*\"skip_speedup\"")
# The step's accounting: dispatches and submits, the GEMMs' FLOPs and rate against Eigen's measured in the same run.
add_test(NAME cli_bench_train_flops_json
  COMMAND sppnet bench train --json --batch 2 --steps 1 --width 0.0625 --no-peer)
set_tests_properties(cli_bench_train_flops_json PROPERTIES ENVIRONMENT "SPPNET_VALIDATION=1" FAIL_REGULAR_EXPRESSION
  "validation:" PASS_REGULAR_EXPRESSION
  "\"dispatches_per_step\": [1-9][^~]*\"eigen_floor_ms\"[^~]*\"eigen_gflops\"[^~]*\"gemm_flops_per_step\"[^~]*\"gflops\"[^~]*\"step_over_eigen_floor\"[^~]*\"submits_per_step\": 1")
add_test(NAME cli_bench_infer_json COMMAND sppnet bench infer --json --steps 1 --fill 0.5 --width 0.0625 --no-peer)
set_tests_properties(cli_bench_infer_json PROPERTIES PASS_REGULAR_EXPRESSION
  "\"infer_ms_per_image\"[^~]*\"layer_ms\"[^~]*\"fc6\"[^~]*\"skip_speedup\"")
# The tests of the PyTorch peer skip (status 77) where Debian's PyTorch is missing; those of its CUDA refusal also
# where PyTorch sees a CUDA device.
set(SKIP_WITHOUT_TORCH "/usr/bin/python3 -c 'import torch' 2>/dev/null || exit 77")
set(SKIP_WITHOUT_TORCH_OR_WITH_CUDA
    "/usr/bin/python3 -c 'import torch, sys; sys.exit(77 if torch.cuda.is_available() else 0)' 2>/dev/null || exit 77")
# The project's PyTorch reference: the paper's 3,055,569 parameters at scale 1 (skipped without python3-torch), and
# bench's lookup of it honouring SPPNET_TORCH_REFERENCE (the error names the path it was given).
add_test(NAME torch_reference_params COMMAND sh -c
  "${SKIP_WITHOUT_TORCH}; exec /usr/bin/python3 \"$0\" --grid 4 --batch 2 --steps 1"
  ${PROJECT_SOURCE_DIR}/scripts/torch_reference.py)
set_tests_properties(torch_reference_params PROPERTIES SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "\"params\": 3055569[^~]*\"samples_per_s\"[^~]*\"infer_ms_per_image\"")
# Where PyTorch is installed, bench train measures the peer in the same run and reports the ratio to it.
add_test(NAME cli_bench_train_peer_json COMMAND sh -c
  "${SKIP_WITHOUT_TORCH}; exec \"$0\" bench train --json --batch 2 --steps 1 --width 0.0625"
  $<TARGET_FILE:sppnet>)
set_tests_properties(cli_bench_train_peer_json PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "SPPNET_VALIDATION=1"
  FAIL_REGULAR_EXPRESSION "validation:"
  PASS_REGULAR_EXPRESSION "\"peer_samples_per_s\": [0-9][^~]*\"ratio\": [0-9][^~]*\"samples_per_s\"")
# The peer on a CUDA device (a GPU machine's PyTorch): where PyTorch sees none, the script refuses in one line and
# bench reports that as the peer's error, its own figures intact.
add_test(NAME torch_reference_cuda_refused COMMAND sh -c
  "${SKIP_WITHOUT_TORCH_OR_WITH_CUDA}; /usr/bin/python3 \"$0\" --grid 4 --batch 2 --steps 1 --device cuda; test $? -eq 2"
  ${PROJECT_SOURCE_DIR}/scripts/torch_reference.py)
set_tests_properties(torch_reference_cuda_refused PROPERTIES SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "error: --device cuda: this PyTorch [^ ]+ sees no CUDA device")
add_test(NAME cli_bench_train_peer_cuda_error COMMAND sh -c
  "${SKIP_WITHOUT_TORCH_OR_WITH_CUDA}; exec \"$0\" bench train --json --batch 2 --steps 1 --width 0.0625 --peer-device cuda"
  $<TARGET_FILE:sppnet>)
set_tests_properties(cli_bench_train_peer_cuda_error PROPERTIES SKIP_RETURN_CODE 77
  PASS_REGULAR_EXPRESSION "\"peer\": {[^~]*sees no CUDA device[^~]*\"samples_per_s\": [0-9]")
add_test(NAME cli_bench_peer_device_checked COMMAND sppnet bench infer --peer-device tpu)
set_tests_properties(cli_bench_peer_device_checked PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_bench_reference_override COMMAND sppnet bench infer --json --steps 1 --width 0.0625)
set_tests_properties(cli_bench_reference_override PROPERTIES
  ENVIRONMENT "SPPNET_TORCH_REFERENCE=no-such-folder/torch_reference.py"
  PASS_REGULAR_EXPRESSION "no-such-folder/torch_reference.py")
add_test(NAME cli_bad_flag COMMAND sppnet bench gemm --grid 17)
set_tests_properties(cli_bad_flag PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_bad_device COMMAND sppnet --device 99 selfcheck)
set_tests_properties(cli_bad_device PROPERTIES PASS_REGULAR_EXPRESSION "error: device 99 does not exist")
# Data-parallel throughput: mpirun -np 2 against one process of two threads, in one run (only where MPI was built).
if(SPPNET_HAVE_MPI)
  add_test(NAME cli_bench_train_ranks_json
    COMMAND sppnet bench train --ranks 2 --json --batch 4 --steps 1 --fill 0.5 --width 0.0625)
  set_tests_properties(cli_bench_train_ranks_json PROPERTIES ENVIRONMENT "SPPNET_VALIDATION=1"
    FAIL_REGULAR_EXPRESSION "validation:" PASS_REGULAR_EXPRESSION
    "\"allreduce_ms\"[^~]*\"one_process_samples_per_s\"[^~]*\"ranks\": 2[^~]*\"ratio\"[^~]*\"samples_per_s\"")
endif()
set_tests_properties(cli_devices cli_selfcheck cli_bench_gemm_json cli_bench_train_json cli_bench_infer_json
  PROPERTIES ENVIRONMENT "SPPNET_VALIDATION=1"
  FAIL_REGULAR_EXPRESSION "validation:")

# Import and info: a gtest that writes a tiny dataset and runs the binary on it.
sppnet_gtest(test_cli_import test_cli_import.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift SQLite::SQLite3)
target_compile_definitions(test_cli_import PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_import sppnet)
# Import's target folder: re-imports that would delete work, `-o .`, leftovers of killed imports.
sppnet_gtest(test_cli_import_target test_cli_import_target.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift)
target_compile_definitions(test_cli_import_target PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_import_target sppnet)

# Train: a gtest that imports the tiny dataset and trains on it.
sppnet_gtest(test_cli_train test_cli_train.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift sppnet_net)
target_compile_definitions(test_cli_train PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_train sppnet)

# bench train --workspace: the training loop timed on the tiny dataset's workspace.
sppnet_gtest(test_cli_bench_workspace test_cli_bench_workspace.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_bench_workspace PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_bench_workspace sppnet)

# COLMAP itself (the Debian package, CPU only) builds a model of rendered images; both of its layouts and its
# database are imported. Skipped when `colmap` is not on PATH.
sppnet_gtest(test_cli_colmap_real test_cli_colmap_real.cpp LIBS Eigen3::Eigen ${OpenCV_LIBS} TIMEOUT 600)
target_compile_definitions(test_cli_colmap_real PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_colmap_real sppnet)

# Eval: a gtest that imports the tiny dataset, trains one epoch and evaluates the model (through the binary, and
# through run_eval, the function other verbs call).
sppnet_gtest(test_cli_eval test_cli_eval.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_verbs sppnet_world sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_eval PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_eval sppnet)

# Localize: a gtest that imports the tiny dataset, trains one epoch and localizes its images.
sppnet_gtest(test_cli_localize test_cli_localize.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_localize PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_localize sppnet)

# Viz: a gtest that imports the tiny dataset, trains one epoch and draws a contribution map.
sppnet_gtest(test_cli_viz test_cli_viz.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_viz PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_viz sppnet)

# Map: a gtest that renders a small scene of known poses and maps it.
sppnet_gtest(test_cli_map test_cli_map.cpp known_pose_scene.cpp ../support/colmap_writer.cpp LIBS sppnet_sift)
target_compile_definitions(test_cli_map PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_map sppnet)

# Scene render: a gtest that renders the demo places at tiny sizes and reads the folder back.
sppnet_gtest(test_cli_scene_render test_cli_scene_render.cpp LIBS sppnet_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_scene_render PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_scene_render sppnet)

# Import of test images the reconstruction lacks (cambridge, colmap --test-poses), on a mapped scene of known poses.
sppnet_gtest(test_cli_import_held_out test_cli_import_held_out.cpp known_pose_scene.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift)
target_compile_definitions(test_cli_import_held_out PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_import_held_out sppnet)

# Demo: `sppnet demo --tiny` end to end (render, map, synth, two trainings, eval with the baseline).
sppnet_gtest(test_cli_demo test_cli_demo.cpp LIBS nlohmann_json::nlohmann_json TIMEOUT 900)
target_compile_definitions(test_cli_demo PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_demo sppnet)

# Fit and recipes: a user's COLMAP model imported and fitted in two minutes, rerun from its recorded recipe.
sppnet_gtest(test_cli_fit test_cli_fit.cpp known_pose_scene.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift sppnet_net nlohmann_json::nlohmann_json TIMEOUT 1200)
target_compile_definitions(test_cli_fit PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_fit sppnet)

# docs/CLI.md and the README against the binary's --help.
sppnet_gtest(test_cli_docs test_cli_docs.cpp)
target_compile_definitions(test_cli_docs PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>" SPPNET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli_docs sppnet)

# Sharded synthesis: shards and a merge, and mpirun ranks (skipped without MPI), give one process's synth.views.
sppnet_gtest(test_cli_shards test_cli_shards.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_shards PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>"
  SPPNET_MPIRUN="$<$<BOOL:${SPPNET_HAVE_MPI}>:${MPIEXEC_EXECUTABLE}>")
add_dependencies(test_cli_shards sppnet)

# Option values every verb refuses alike: not finite, empty, signed or wrapped.
sppnet_gtest(test_cli_options test_cli_options.cpp LIBS sppnet_core nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_options PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_options sppnet)

# `synth` as a user runs it: what its options do to the views it writes, and bad workspaces.
sppnet_gtest(test_cli_synth test_cli_synth.cpp tiny_dataset.cpp known_pose_scene.cpp ../support/colmap_writer.cpp
  LIBS sppnet_synthesis sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_synth PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>")
add_dependencies(test_cli_synth sppnet)

# Data-parallel training as a user runs it: mpirun -np 2 logs one process's losses, resumes either way (skipped
# without MPI).
sppnet_gtest(test_cli_train_ranks test_cli_train_ranks.cpp tiny_dataset.cpp ../support/colmap_writer.cpp
  LIBS sppnet_sift nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_train_ranks PRIVATE SPPNET_BINARY="$<TARGET_FILE:sppnet>"
  SPPNET_MPIRUN="$<$<BOOL:${SPPNET_HAVE_MPI}>:${MPIEXEC_EXECUTABLE}>")
add_dependencies(test_cli_train_ranks sppnet)
