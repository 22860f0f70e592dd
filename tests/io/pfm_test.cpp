#include <cmath>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/io/pfm.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

TEST(Pfm, RoundTripKeepsValuesAndInvalidPixels) {
  const auto dir = test::freshTempDir("pfm");
  ImageF32 image(3, 2);
  const float values[6] = {1.5f, -2.0f, std::nanf(""), 1e6f, 0.0f, 7.25f};
  std::copy(values, values + 6, image.data());
  writePfm(dir / "a.pfm", image);
  const ImageF32 back = readPfm(dir / "a.pfm");
  ASSERT_EQ(back.width(), 3);
  ASSERT_EQ(back.height(), 2);
  for (int i = 0; i < 6; ++i) {
    if (std::isnan(values[i])) EXPECT_TRUE(std::isnan(back.data()[i]));
    else EXPECT_EQ(back.data()[i], values[i]);
  }
  // Middlebury layout: bottom row first, invalid written as +inf.
  std::ifstream in(dir / "a.pfm", std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(header.substr(0, 10), "Pf\n3 2\n-1\n");
  float first;
  std::memcpy(&first, header.data() + 10, 4);
  EXPECT_EQ(first, 1e6f);
  float third_of_top;
  std::memcpy(&third_of_top, header.data() + 10 + 5 * 4, 4);
  EXPECT_TRUE(std::isinf(third_of_top));
}

TEST(Pfm, ReadsBigEndianFiles) {
  const auto dir = test::freshTempDir("pfm_be");
  std::string bytes = "Pf\n1 1\n1.0\n";
  const unsigned char be[4] = {0x40, 0x49, 0x0f, 0xdb};  // 3.14159274 big-endian
  bytes.append(reinterpret_cast<const char*>(be), 4);
  std::ofstream(dir / "be.pfm", std::ios::binary) << bytes;
  EXPECT_FLOAT_EQ(readPfm(dir / "be.pfm")(0, 0), 3.14159274f);
}

TEST(Pfm, BadFilesAreErrorsNamingTheFile) {
  const auto dir = test::freshTempDir("pfm_bad");
  std::ofstream(dir / "text.pfm") << "hello";
  std::ofstream(dir / "short.pfm", std::ios::binary) << "Pf\n4 4\n-1\n" << std::string(10, '\0');
  for (const char* name : {"text.pfm", "short.pfm", "missing.pfm"}) {
    try {
      readPfm(dir / name);
      FAIL() << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(Pfm, WriteIntoAMissingDirectoryFailsCleanly) {
  const auto dir = test::freshTempDir("pfm_nodir");
  EXPECT_THROW(writePfm(dir / "no" / "such" / "x.pfm", ImageF32(2, 2)), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

}  // namespace
}  // namespace stereonav::io
