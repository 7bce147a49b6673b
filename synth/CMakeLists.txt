# The plain scene types of scene.h and every convention conversion (Eigen only): all that net/ uses from synth/,
# so the lean engine links no file format, database, OpenCV or Embree.
add_library(sppnet_scene STATIC conventions.cpp)
target_link_libraries(sppnet_scene PUBLIC Eigen3::Eigen)

# Scene data, file formats and workspaces (Eigen, zlib, nlohmann-json); SIFT in sppnet_synth_features (OpenCV).
add_library(sppnet_synth STATIC
  format_error.cpp
  io/text_lines.cpp
  io/byte_reader.cpp
  io/byte_writer.cpp
  io/checked_file.cpp
  io/nvm.cpp
  io/cambridge.cpp
  io/colmap_cameras.cpp
  io/colmap_text.cpp
  io/colmap_binary.cpp
  io/colmap_model.cpp
  io/image_list.cpp
  io/seven_scenes.cpp
  io/colmap_database.cpp
  view_store.cpp
  map_store.cpp
  map_split.cpp
  workspace.cpp
  view_lookup.cpp
)
target_link_libraries(sppnet_synth PUBLIC sppnet_scene Eigen3::Eigen PRIVATE ZLIB::ZLIB SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_sources(sppnet_synth PRIVATE keypoint_association.cpp)

# SIFT and image files (OpenCV): kept apart so that only the `sppnet` executable links OpenCV.
add_library(sppnet_synth_features STATIC features/sift.cpp features/image_size.cpp)
target_include_directories(sppnet_synth_features PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sppnet_synth_features PUBLIC sppnet_synth ${OpenCV_LIBS})

# Map building from images of known pose (`sppnet map`): pairs, matching, epipolar checks, tracks, triangulation.
add_library(sppnet_synth_mapping STATIC
  mapping/undistortion.cpp
  mapping/pair_selection.cpp
  mapping/feature_matching.cpp
  mapping/epipolar_verification.cpp
  mapping/tracks.cpp
  mapping/triangulation.cpp
  mapping/known_pose_mapper.cpp
)
target_link_libraries(sppnet_synth_mapping PUBLIC sppnet_synth)

# Synthetic views (paper §4): pose augmentation, pruning, projection, Embree visibility, realism, the compact store.
find_package(Threads REQUIRED)
add_library(sppnet_synthesis STATIC
  synthesis/plane_fit.cpp
  synthesis/pose_augmentation.cpp
  synthesis/embree_device.cpp
  synthesis/point_index.cpp
  synthesis/surface_proxy.cpp
  synthesis/random.cpp
  synthesis/map_visibility.cpp
  synthesis/realism.cpp
  synthesis/duplicate_filter.cpp
  synthesis/synthesizer.cpp
  synthesis/synthetic_store.cpp
  synthesis/synthesis_shard.cpp
  synthesis/synthetic_view_builder.cpp
  synthesis/views_at_poses.cpp
)
target_include_directories(sppnet_synthesis PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sppnet_synthesis PUBLIC sppnet_synth embree PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads)

# Demo places (`sppnet scene render`): procedural textures, Embree ray casting, camera paths, dataset files.
# The presets' JSON (assets/*.json) is embedded in a generated header, so an installed binary needs no source tree.
set(SPPNET_RENDER_PRESETS courtyard room)
set(render_preset_entries "")
foreach(preset IN LISTS SPPNET_RENDER_PRESETS)
  set(preset_file ${PROJECT_SOURCE_DIR}/assets/${preset}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${preset_file})
  file(READ ${preset_file} preset_text)
  string(APPEND render_preset_entries "    std::pair<const char*, const char*>{\"${preset}\", R\"sppnet_asset(${preset_text})sppnet_asset\"},\n")
endforeach()
list(LENGTH SPPNET_RENDER_PRESETS render_preset_count)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/render/preset_assets.h.new
  "#pragma once\n// Generated from assets/*.json by synth/CMakeLists.txt; do not edit.\n#include <array>\n#include <utility>\n\n"
  "namespace sppnet::synth::render {\ninline constexpr std::array<std::pair<const char*, const char*>, ${render_preset_count}> kPresets = {\n"
  "${render_preset_entries}};\n}  // namespace sppnet::synth::render\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/render/preset_assets.h.new ${CMAKE_CURRENT_BINARY_DIR}/render/preset_assets.h
  COPYONLY)
find_package(Threads REQUIRED)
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
target_link_libraries(sppnet_render PUBLIC sppnet_synth embree ${OpenCV_LIBS} PRIVATE nlohmann_json::nlohmann_json
  Threads::Threads)
