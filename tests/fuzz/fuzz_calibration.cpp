// Stereo calibration files (OpenCV YAML or XML, what `stereonav calibrate` writes). The content picks
// the parser (a first '<' is XML, through cv::FileStorage; else YAML, through yaml-cpp), and the
// first byte picks the file's extension, which must not matter.
#include "fuzz_support.hpp"
#include "stereonav/io/calibration_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const char* ext = data[0] % 2 ? ".xml" : ".yaml";
  stereonav::fuzz::expectParsedOrRefused(
      [&] { stereonav::io::readStereoCalibration(stereonav::fuzz::asFile(data + 1, size - 1, ext)); });
  return 0;
}
