// KITTI's calib.txt and poses.txt (io/kitti.hpp); the first byte picks which.
#include "fuzz_support.hpp"
#include "stereonav/io/kitti.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::filesystem::path path = stereonav::fuzz::asFile(data + 1, size - 1, ".txt");
  if (data[0] % 2) {
    stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readKittiCalibration(path, 1226, 370); });
  } else {
    stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readKittiPoses(path); });
  }
  return 0;
}
