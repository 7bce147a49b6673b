# synth/ is cut by what each part is (docs/DESIGN.md, "Layout"): the core every part and net/ links, file formats
# and workspaces, SIFT and map building, Embree glue, the demo renderer and the synthetic views of the paper's §4.
find_package(Threads REQUIRED)

# The core: scene types and conventions, format errors, the checked-file framing, atomic writes, parallel_for and
# the clock. Eigen, zlib and threads only: net/ links it, so the lean engine links no OpenCV, Embree or database.
add_library(sppnet_core STATIC
  core/conventions.cpp
  core/format_error.cpp
  core/byte_reader.cpp
  core/byte_writer.cpp
  core/checked_file.cpp
  core/atomic_write.cpp
)
target_link_libraries(sppnet_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE ZLIB::ZLIB)

# File formats (NVM, COLMAP, Cambridge, 7-Scenes, image lists) and workspaces (map, view stores, scene.json).
add_library(sppnet_io STATIC
  io/text_lines.cpp
  io/dataset_names.cpp
  io/nvm.cpp
  io/cambridge.cpp
  io/colmap_cameras.cpp
  io/colmap_text.cpp
  io/colmap_binary.cpp
  io/colmap_model.cpp
  io/image_list.cpp
  io/seven_scenes.cpp
  io/colmap_database.cpp
  io/view_store.cpp
  io/map_store.cpp
  io/map_split.cpp
  io/workspace.cpp
  io/view_lookup.cpp
  io/keypoint_association.cpp
)
target_link_libraries(sppnet_io PUBLIC sppnet_core PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json)

# Structure from motion: SIFT and image files (OpenCV: only the `sppnet` executable links it) ...
add_library(sppnet_sift STATIC sfm/sift.cpp sfm/image_size.cpp sfm/image_file.cpp)
target_include_directories(sppnet_sift PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sppnet_sift PUBLIC sppnet_io ${OpenCV_LIBS})
# ... and map building from images of known pose (`sppnet map`): pairs, matching, epipolar checks, tracks,
# triangulation.
add_library(sppnet_mapping STATIC
  sfm/undistortion.cpp
  sfm/pair_selection.cpp
  sfm/feature_matching.cpp
  sfm/epipolar_verification.cpp
  sfm/tracks.cpp
  sfm/triangulation.cpp
  sfm/known_pose_mapper.cpp
)
target_link_libraries(sppnet_mapping PUBLIC sppnet_io)

# Embree 3 glue shared by the renderer and the synthesis: the device and fully filled rays.
add_library(sppnet_embree STATIC embree/embree_device.cpp)
target_link_libraries(sppnet_embree PUBLIC sppnet_core embree)

# Synthetic views (paper §4): pose augmentation, pruning, projection, Embree visibility, realism, the compact store.
add_library(sppnet_synthesis STATIC
  synthesis/plane_fit.cpp
  synthesis/pose_augmentation.cpp
  synthesis/point_index.cpp
  synthesis/surface_proxy.cpp
  synthesis/random.cpp
  synthesis/map_visibility.cpp
  synthesis/realism.cpp
  synthesis/surface_transfer.cpp
  synthesis/scale_window.cpp
  synthesis/duplicate_filter.cpp
  synthesis/synthesizer.cpp
  synthesis/synthetic_store.cpp
  synthesis/synthesis_shard.cpp
  synthesis/synthetic_view_builder.cpp
  synthesis/views_at_poses.cpp
)
target_include_directories(sppnet_synthesis PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sppnet_synthesis PUBLIC sppnet_io sppnet_embree PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)

# Demo places (`sppnet scene render`): procedural textures, Embree ray casting, camera paths, dataset files.
# The presets' JSON (assets/*.json) is embedded in a generated header, so an installed binary needs no source tree.
set(render_preset_files "")
foreach(preset IN ITEMS courtyard room)
  list(APPEND render_preset_files "${preset}=${PROJECT_SOURCE_DIR}/assets/${preset}.json")
endforeach()
sppnet_embed_json(HEADER ${CMAKE_CURRENT_BINARY_DIR}/render/preset_assets.h NAMESPACE sppnet::synth::render
  ARRAY kPresets FILES ${render_preset_files})
add_library(sppnet_render STATIC
  render/scene_description.cpp
  render/procedural_texture.cpp
  render/raycaster.cpp
  render/image_renderer.cpp
  render/trajectory.cpp
  render/dataset_files.cpp
  render/render_scene.cpp
  render/presets.cpp
)
target_include_directories(sppnet_render PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(sppnet_render PUBLIC sppnet_io sppnet_embree ${OpenCV_LIBS} PRIVATE nlohmann_json::nlohmann_json)
