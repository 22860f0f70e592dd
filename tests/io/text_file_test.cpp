// Text files whose size the user decides are refused before they are read.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/io/text_file.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

std::string errorOf(const std::filesystem::path& p, std::uintmax_t max_bytes) {
  try {
    readTextFileBounded(p, max_bytes, "world", "give a world file");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  return "";
}

TEST(TextFile, ReadsAFileUpToItsLimit) {
  const std::filesystem::path dir = test::freshTempDir("text_file");
  std::ofstream(dir / "w.yaml") << "bounds: [0, 0, 5, 4]\n";
  EXPECT_EQ(readTextFileBounded(dir / "w.yaml", 21, "world"), "bounds: [0, 0, 5, 4]\n");
  EXPECT_EQ(errorOf(dir / "w.yaml", 20), "world '" + (dir / "w.yaml").string() + "': 21 bytes; such a file is at most 20 bytes");
}

TEST(TextFile, RefusesMissingFilesAndFoldersWithTheHint) {
  const std::filesystem::path dir = test::freshTempDir("text_file_missing");
  EXPECT_EQ(errorOf(dir / "none.yaml", 1024), "world '" + (dir / "none.yaml").string() + "': no such file; give a world file");
  EXPECT_NE(errorOf(dir, 1024).find("no such file"), std::string::npos);
}

TEST(TextFile, RefusesAHugeFileWithoutReadingIt) {
  const std::filesystem::path dir = test::freshTempDir("text_file_huge");
  const std::filesystem::path huge = dir / "huge.yaml";
  std::ofstream(huge).put('x');
  std::filesystem::resize_file(huge, 10ull << 30);  // 10 GB, sparse: nothing is written, nothing may be read
  EXPECT_NE(errorOf(huge, 16u << 20).find("10737418240 bytes; such a file is at most 16 MB"), std::string::npos);
  std::filesystem::remove(huge);
}

}  // namespace
}  // namespace stereonav::io
