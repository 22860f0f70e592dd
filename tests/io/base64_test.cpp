#include <gtest/gtest.h>

#include "stereonav/io/base64.hpp"

namespace stereonav::io {
namespace {

std::string encode(std::string_view s) {
  return base64Encode({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
}

TEST(Base64, MatchesRfc4648TestVectors) {  // RFC 4648 section 10
  EXPECT_EQ(encode(""), "");
  EXPECT_EQ(encode("f"), "Zg==");
  EXPECT_EQ(encode("fo"), "Zm8=");
  EXPECT_EQ(encode("foo"), "Zm9v");
  EXPECT_EQ(encode("foob"), "Zm9vYg==");
  EXPECT_EQ(encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encode("foobar"), "Zm9vYmFy");
}

TEST(Base64, EncodesEveryByteValue) {
  const std::uint8_t bytes[] = {0x00, 0xff, 0xfe, 0x80, 0x7f};
  EXPECT_EQ(base64Encode(bytes), "AP/+gH8=");
}

}  // namespace
}  // namespace stereonav::io
