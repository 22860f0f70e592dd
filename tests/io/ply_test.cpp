#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "stereonav/io/ply.hpp"
#include "test_support.hpp"

namespace stereonav::io {
namespace {

TEST(Ply, BinaryLittleEndianWithColour) {
  const auto dir = test::freshTempDir("ply");
  CameraPointCloud cloud(2);
  cloud[0] = CameraPoint{0.5f, -0.25f, 2.0f, 0, 0, Rgb8{10, 20, 30}};
  cloud[1] = CameraPoint{1.0f, 1.0f, 3.0f, 1, 0, Rgb8{255, 0, 1}};
  writePly(dir / "p.ply", cloud);
  std::ifstream in(dir / "p.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const auto end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex 2"), std::string::npos);
  EXPECT_NE(header.find("property uchar red"), std::string::npos);
  const char* body = bytes.data() + end + 11;
  ASSERT_EQ(bytes.size() - (end + 11), 2u * 15u);
  float xyz[3];
  std::memcpy(xyz, body + 15, 12);
  EXPECT_EQ(xyz[0], 1.0f);
  EXPECT_EQ(xyz[2], 3.0f);
  EXPECT_EQ(static_cast<unsigned char>(body[15 + 12]), 255);
  EXPECT_EQ(static_cast<unsigned char>(body[2 * 15 - 1]), 1);
}

}  // namespace
}  // namespace stereonav::io
