// Images through OpenCV's decoders as stereonav reads them (io/image_io.hpp): PGM/PPM and PNG (the
// first byte picks which), grey and colour, and a ground-truth disparity PNG.
#include "fuzz_support.hpp"
#include "stereonav/io/disparity_io.hpp"
#include "stereonav/io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const char* ext = data[0] % 3 == 0 ? ".pgm" : data[0] % 3 == 1 ? ".ppm" : ".png";
  const std::filesystem::path path = stereonav::fuzz::asFile(data + 1, size - 1, ext);
  stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readGreyImage(path); });
  stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readColourImage(path); });
  stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readDisparity(path, 4.0); });
  return 0;
}
