#include "test_support.hpp"

namespace stereonav::test {

std::filesystem::path sharedDataDir() {
  if (const char* env = std::getenv("STEREONAV_SHARED_DATA")) return env;
  return STEREONAV_SHARED_DATA_DIR;
}

ImageU8 randomImage(int width, int height, std::uint64_t seed) {
  Rng rng(seed);
  ImageU8 image(width, height);
  for (auto& p : image.pixels()) p = static_cast<std::uint8_t>(rng.nextU64() & 0xFF);
  return image;
}

std::filesystem::path freshTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("stereonav_test_" + name + "_" +
                                                             std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace stereonav::test
