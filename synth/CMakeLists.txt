# Scene data, file formats and workspaces (Eigen, zlib, nlohmann-json); SIFT in sppnet_synth_features (OpenCV).
add_library(sppnet_synth STATIC
  conventions.cpp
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
target_link_libraries(sppnet_synth PUBLIC Eigen3::Eigen PRIVATE ZLIB::ZLIB SQLite::SQLite3 nlohmann_json::nlohmann_json)
target_sources(sppnet_synth PRIVATE keypoint_association.cpp)

# SIFT and image files (OpenCV): kept apart so that only the `sppnet` executable links OpenCV.
add_library(sppnet_synth_features STATIC features/sift.cpp features/image_size.cpp)
target_include_directories(sppnet_synth_features PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(sppnet_synth_features PUBLIC sppnet_synth ${OpenCV_LIBS})
