find_package(OpenMP REQUIRED)  # Eigen's GEMM uses every core in the benchmarks' reference

add_library(sppnet_cli STATIC cli_common.cpp bench_gemm.cpp bench_train.cpp bench_ranks.cpp selfcheck.cpp)
target_link_libraries(sppnet_cli PUBLIC sppnet_net CLI11::CLI11 nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# bench train/infer find the project's PyTorch reference in this source tree (SPPNET_TORCH_REFERENCE overrides).
target_compile_definitions(sppnet_cli PRIVATE SPPNET_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
# bench train --ranks starts mpirun (found by CMake's FindMPI; "mpirun" from PATH where MPI was not found).
target_compile_definitions(sppnet_cli PRIVATE SPPNET_MPIRUN="$<IF:$<BOOL:${SPPNET_HAVE_MPI}>,${MPIEXEC_EXECUTABLE},mpirun>")

# What the verbs that read workspaces share: the trained model's file, CSV text and atomic report files.
add_library(sppnet_verb_common STATIC model_file.cpp text_report.cpp)
target_link_libraries(sppnet_verb_common PUBLIC sppnet_net sppnet_synth nlohmann_json::nlohmann_json)

# Dataset import and workspaces need OpenCV (SIFT): linked into `sppnet` only, never into sppnet-bench.
# Leftovers of killed runs (NAME.tmp-PID, NAME.old-PID): found and removed by any verb that writes atomically.
add_library(sppnet_stale_files STATIC stale_files.cpp)

add_library(sppnet_import STATIC import.cpp import_pipeline.cpp import_target.cpp held_out_views.cpp)
target_link_libraries(sppnet_import PUBLIC sppnet_synth_features sppnet_stale_files CLI11::CLI11)

# The synthetic views of a workspace as a trainer's view source (rebuilt from synth.views on demand).
add_library(sppnet_synthetic_views STATIC synthetic_views.cpp)
target_link_libraries(sppnet_synthetic_views PUBLIC sppnet_net sppnet_synthesis)
# `sppnet synth WS`: makes them.
add_library(sppnet_synth_verb STATIC synth.cpp bench_synth.cpp)
target_link_libraries(sppnet_synth_verb PUBLIC sppnet_synthesis CLI11::CLI11 nlohmann_json::nlohmann_json)

# Training reads workspaces (sppnet_synth): `sppnet` only.
add_library(sppnet_train STATIC train.cpp loss_curve.cpp model_lock.cpp)
target_link_libraries(sppnet_train PUBLIC sppnet_verb_common sppnet_synthetic_views sppnet_report sppnet_stale_files CLI11::CLI11)

# Evaluation reports: statistics and the CDF plot are plain C++ (unit-tested on their own); the verb reads workspaces.
add_library(sppnet_report STATIC pose_metrics.cpp svg_plot.cpp)
# The geometric baseline (descriptor matching against the map, PnP RANSAC: OpenCV), unit-tested on its own.
add_library(sppnet_pnp_baseline STATIC map_matcher.cpp map_matched_keypoints.cpp pnp_baseline.cpp)
target_link_libraries(sppnet_pnp_baseline PUBLIC sppnet_synth_features)
add_library(sppnet_eval STATIC eval.cpp eval_frames_csv.cpp)
target_link_libraries(sppnet_eval PUBLIC sppnet_report sppnet_pnp_baseline sppnet_query sppnet_verb_common sppnet_synthesis CLI11::CLI11)

# Localization and feature-contribution maps read query images (SIFT, OpenCV): `sppnet` only.
add_library(sppnet_query STATIC query_images.cpp)
target_link_libraries(sppnet_query PUBLIC sppnet_verb_common sppnet_synth_features CLI11::CLI11)
add_library(sppnet_localize STATIC localize.cpp)
target_link_libraries(sppnet_localize PUBLIC sppnet_query sppnet_verb_common CLI11::CLI11)
# The contribution map's drawing is pure (image and numbers in, image out), unit-tested on its own.
add_library(sppnet_contribution_plot STATIC contribution_plot.cpp)
target_link_libraries(sppnet_contribution_plot PUBLIC sppnet_synth_features)
add_library(sppnet_viz STATIC viz.cpp)
target_link_libraries(sppnet_viz PUBLIC sppnet_contribution_plot sppnet_query sppnet_verb_common CLI11::CLI11)

# Map building from images of known pose (`sppnet map`): SIFT, matching and triangulation (OpenCV).
add_library(sppnet_map STATIC map_build.cpp map_colmap.cpp)
target_link_libraries(sppnet_map PUBLIC sppnet_import sppnet_synth_mapping CLI11::CLI11 PRIVATE nlohmann_json::nlohmann_json SQLite::SQLite3)

# Demo places (`sppnet scene render`): Embree ray casting of the assets' scenes (synth/render).
add_library(sppnet_scene_render STATIC scene_render.cpp)
target_link_libraries(sppnet_scene_render PUBLIC sppnet_render sppnet_stale_files CLI11::CLI11)

# `sppnet demo`: every verb above, in order, on the rendered courtyard.
add_library(sppnet_demo STATIC demo.cpp)
target_link_libraries(sppnet_demo PUBLIC sppnet_scene_render sppnet_map sppnet_synth_verb sppnet_train sppnet_eval)

add_executable(sppnet main.cpp)
target_link_libraries(sppnet PRIVATE sppnet_world sppnet_demo sppnet_scene_render sppnet_map sppnet_cli sppnet_import sppnet_train sppnet_eval sppnet_localize sppnet_viz)

# The lean benchmark binary: runtime + net only, statically linked C++ runtime so it runs on a bare GPU machine.
add_executable(sppnet-bench bench_main.cpp)
target_link_libraries(sppnet-bench PRIVATE sppnet_world_single sppnet_cli -static-libstdc++ -static-libgcc)
