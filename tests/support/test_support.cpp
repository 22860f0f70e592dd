#include "test_support.hpp"

#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include <gtest/gtest.h>

#include <unistd.h>

#include "stereonav/core/error.hpp"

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

void expectErrorMentioning(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << part << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

namespace {

/// The directories this process made, removed when it ends with every test passed (a failed test's
/// are kept to look at, as with STEREONAV_KEEP_TEST_DIRS set).
class TempDirs {
 public:
  void add(const std::filesystem::path& dir) { dirs_.push_back(dir); }
  ~TempDirs() {
    if (std::getenv("STEREONAV_KEEP_TEST_DIRS") || ::testing::UnitTest::GetInstance()->Failed()) return;
    std::error_code ec;
    for (const auto& dir : dirs_) std::filesystem::remove_all(dir, ec);
  }

 private:
  std::vector<std::filesystem::path> dirs_;
};

}  // namespace

std::filesystem::path freshTempDir(const std::string& name) {
  // The process id, not gtest's random seed: CTest runs the tests of one binary as concurrent
  // processes, and the seed (the clock's milliseconds) can be the same in two of them.
  const auto dir = std::filesystem::temp_directory_path() / ("stereonav_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // Made after gtest's own singleton, so destroyed before it.
  static TempDirs made;
  made.add(dir);
  return dir;
}

std::string readTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace stereonav::test
