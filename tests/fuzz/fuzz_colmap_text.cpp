// One file of a COLMAP text model (SPPNET_FUZZ_FILE: cameras.txt, images.txt or points3D.txt) from the input,
// the other two small and valid; read_colmap_text and then colmap_to_map, which checks the references.
#include "fuzz_input.h"
#include "synth/io/colmap_model.h"

namespace {
constexpr const char* kCameras = "1 PINHOLE 640 480 500 500 320 240\n";
constexpr const char* kImages = "1 1 0 0 0 0 0 0 1 a.png\n10 20 1 30 40 -1\n2 1 0 0 0 1 0 0 1 b.png\n10 20 1\n";
constexpr const char* kPoints = "1 0 0 5 255 0 0 0.5 1 0 2 0\n";

void write_text(const char* name, const char* text) {
  const std::string s(text);
  sppnet::fuzz::write_input(name, reinterpret_cast<const uint8_t*>(s.data()), s.size());
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string fuzzed = SPPNET_FUZZ_FILE;
  write_text("cameras.txt", kCameras);
  write_text("images.txt", kImages);
  write_text("points3D.txt", kPoints);
  sppnet::fuzz::write_input(fuzzed, data, size);
  const std::string dir = sppnet::fuzz::work_dir().string();
  sppnet::fuzz::expect_only_format_errors(
      [&] { sppnet::synth::io::colmap_to_map(sppnet::synth::io::read_colmap_text(dir)); });
  return 0;
}
