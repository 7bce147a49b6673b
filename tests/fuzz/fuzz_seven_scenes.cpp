// 7-Scenes pose file and split file (synth::io::read_seven_scenes_pose, read_seven_scenes_split): the same
// bytes go to both.
#include "fuzz_input.h"
#include "synth/io/seven_scenes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = sppnet::fuzz::write_input("frame-000000.pose.txt", data, size);
  sppnet::fuzz::expect_only_format_errors([&] { sppnet::synth::io::read_seven_scenes_pose(path); });
  sppnet::fuzz::expect_only_format_errors([&] { sppnet::synth::io::read_seven_scenes_split(path); });
  return 0;
}
