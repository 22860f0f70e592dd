// PFM images (disparity and depth, io/pfm.hpp).
#include "fuzz_support.hpp"
#include "stereonav/io/pfm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readPfm(stereonav::fuzz::asFile(data, size, ".pfm")); });
  return 0;
}
