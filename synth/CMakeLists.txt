# Scene data and file formats. Eigen only so far; OpenCV and Embree join with SIFT and view synthesis.
add_library(sppnet_synth STATIC
  conventions.cpp
  format_error.cpp
  io/text_lines.cpp
  io/byte_reader.cpp
  io/nvm.cpp
  io/cambridge.cpp
  io/colmap_cameras.cpp
  io/colmap_text.cpp
  io/colmap_binary.cpp
  io/colmap_model.cpp
)
target_link_libraries(sppnet_synth PUBLIC Eigen3::Eigen)
