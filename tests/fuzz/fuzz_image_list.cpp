// Image list of --test-list (synth::io::read_image_list).
#include "fuzz_input.h"
#include "synth/io/image_list.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = sppnet::fuzz::write_input("test.txt", data, size);
  sppnet::fuzz::expect_only_format_errors([&] { sppnet::synth::io::read_image_list(path); });
  return 0;
}
