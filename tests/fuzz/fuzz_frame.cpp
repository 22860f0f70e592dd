// frame.yaml (io/frame_io.hpp): a stereo frame's geometry, head angles and pose.
#include "fuzz_support.hpp"
#include "stereonav/io/frame_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stereonav::fuzz::expectParsedOrRefused(
      [&] { stereonav::io::readFrameInfo(stereonav::fuzz::asFile(data, size, ".yaml")); });
  return 0;
}
