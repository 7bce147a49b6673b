# apps/ holds the command line, one file per verb, and beside it the libraries the verbs share, one per folder:
# bench/ (the benchmarks), evaluation/ (model files, metrics, the PnP baseline, held-out and query views),
# report/ (plots, curves, tables, CSV), workspace/ (imports, locks, leftovers, synthetic views for training).
find_package(OpenMP REQUIRED)  # Eigen's GEMM uses every core in the benchmarks' reference

# Benchmarks of the engine (runtime + net only: the lean sppnet-bench links them).
add_library(sppnet_bench STATIC bench/bench_gemm.cpp bench/bench_train.cpp bench/bench_train_shared.cpp bench/bench_ranks.cpp)
target_link_libraries(sppnet_bench PUBLIC sppnet_net nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# bench train/infer find the project's PyTorch reference in this source tree (SPPNET_TORCH_REFERENCE overrides).
target_compile_definitions(sppnet_bench PRIVATE SPPNET_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
# bench train --ranks starts mpirun (found by CMake's FindMPI; "mpirun" from PATH where MPI was not found).
target_compile_definitions(sppnet_bench PRIVATE SPPNET_MPIRUN="$<IF:$<BOOL:${SPPNET_HAVE_MPI}>,${MPIEXEC_EXECUTABLE},mpirun>")
# bench synth: synthetic views per second on a generated map (synth/synthesis, Embree).
add_library(sppnet_bench_synth STATIC bench/bench_synth.cpp)
target_link_libraries(sppnet_bench_synth PUBLIC sppnet_synthesis CLI11::CLI11 nlohmann_json::nlohmann_json)
# bench train --workspace: the training loop on a workspace's views (synthetic ones rebuilt: OpenCV, Embree).
add_library(sppnet_bench_workspace STATIC bench_train_workspace.cpp)
target_link_libraries(sppnet_bench_workspace PUBLIC sppnet_bench sppnet_workspace)

# The verbs every sppnet binary has (devices, selfcheck, bench) and the error → exit-status policy.
add_library(sppnet_cli STATIC cli_common.cpp devices.cpp selfcheck.cpp bench.cpp)
target_link_libraries(sppnet_cli PUBLIC sppnet_bench CLI11::CLI11)

# Evaluation: model files, pose metrics, the geometric baseline (descriptor matching against the map, PnP RANSAC:
# OpenCV), held-out test views and query images (SIFT).
add_library(sppnet_evaluation STATIC
  evaluation/model_file.cpp
  evaluation/pose_metrics.cpp
  evaluation/map_matcher.cpp
  evaluation/map_matched_keypoints.cpp
  evaluation/pnp_baseline.cpp
  evaluation/held_out_views.cpp
  evaluation/query_images.cpp
  evaluation/error_series.cpp
  evaluation/localization_runs.cpp
  evaluation/realism_report.cpp
)
target_link_libraries(sppnet_evaluation PUBLIC sppnet_net sppnet_synthesis sppnet_sift CLI11::CLI11
  nlohmann_json::nlohmann_json)

# Reports: SVG plots and loss curves, CSV text, atomic report files, feature-contribution drawings (OpenCV).
add_library(sppnet_report STATIC
  report/text_report.cpp
  report/svg_plot.cpp
  report/loss_curve.cpp
  report/eval_frames_csv.cpp
  report/eval_table.cpp
  report/contribution_plot.cpp
  report/realism_overlay.cpp
  report/progress_bar.cpp
)
target_link_libraries(sppnet_report PUBLIC sppnet_evaluation)

# Workspaces as the verbs handle them: import pipeline and target folder, leftovers of killed runs, model locks,
# maps built by COLMAP, and the synthetic views of a workspace as a trainer's view source.
add_library(sppnet_workspace STATIC
  workspace/stale_files.cpp
  workspace/import_target.cpp
  workspace/import_pipeline.cpp
  workspace/run_lock.cpp
  workspace/map_colmap.cpp
  workspace/synthetic_views.cpp
)
target_link_libraries(sppnet_workspace PUBLIC sppnet_report sppnet_synthesis PRIVATE nlohmann_json::nlohmann_json
  SQLite::SQLite3)

# The verbs of `sppnet` that read or write workspaces (OpenCV and Embree: never in sppnet-bench), and comparison/,
# which sits at their layer because it runs the eval verb's run_eval for the demo's real-only vs real+synthetic
# report.
# recipe/: the built-in recipes (assets/recipes/*.json, embedded) and how a recipe's sections reach the verbs'
# options; fit: the whole job on a workspace, which the demo runs too.
sppnet_embed_json(HEADER ${CMAKE_CURRENT_BINARY_DIR}/recipe/recipe_assets.h NAMESPACE sppnet::apps ARRAY kRecipes
  FILES cpu=${PROJECT_SOURCE_DIR}/assets/recipes/cpu.json paper=${PROJECT_SOURCE_DIR}/assets/recipes/paper.json
        tiny=${PROJECT_SOURCE_DIR}/assets/recipes/tiny.json)
add_library(sppnet_verbs STATIC
  import.cpp info.cpp scene_render.cpp map_build.cpp synth.cpp train.cpp eval.cpp localize.cpp viz.cpp demo.cpp
  fit.cpp recipe_verb.cpp comparison/real_vs_synthetic.cpp recipe/recipe.cpp)
target_include_directories(sppnet_verbs PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(sppnet_verbs PUBLIC sppnet_cli sppnet_report sppnet_workspace sppnet_bench_synth sppnet_bench_workspace sppnet_mapping
  sppnet_render PRIVATE SQLite::SQLite3)

add_executable(sppnet main.cpp)
target_link_libraries(sppnet PRIVATE sppnet_world sppnet_verbs)

# The lean benchmark binary: runtime + net only, statically linked C++ runtime so it runs on a bare GPU machine.
add_executable(sppnet-bench bench_main.cpp)
target_link_libraries(sppnet-bench PRIVATE sppnet_world_single sppnet_cli -static-libstdc++ -static-libgcc)
