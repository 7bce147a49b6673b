// Cambridge Landmarks pose list (synth::io::read_cambridge_list).
#include "fuzz_input.h"
#include "synth/io/cambridge.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = sppnet::fuzz::write_input("dataset_train.txt", data, size);
  sppnet::fuzz::expect_only_format_errors([&] { sppnet::synth::io::read_cambridge_list(path); });
  return 0;
}
