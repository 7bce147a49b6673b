// NVM_V3 reconstruction (synth::io::read_nvm), every image 640×480.
#include "fuzz_input.h"
#include "synth/io/nvm.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = sppnet::fuzz::write_input("input.nvm", data, size);
  sppnet::fuzz::expect_only_format_errors(
      [&] { sppnet::synth::io::read_nvm(path, sppnet::synth::io::same_size_for_all(640, 480)); });
  return 0;
}
