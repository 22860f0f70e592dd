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

TEST(Base64, DecodesWhatItEncodesAndRefusesTheRest) {
  for (std::string_view s : {"", "f", "fo", "foo", "foob", "fooba", "foobar"}) {
    const auto bytes = base64Decode(encode(s));
    ASSERT_TRUE(bytes.has_value()) << s;
    EXPECT_EQ(std::string(bytes->begin(), bytes->end()), s);
  }
  EXPECT_FALSE(base64Decode("Zg=").has_value());   // not a multiple of 4
  EXPECT_FALSE(base64Decode("Z*==").has_value());  // not the alphabet
  EXPECT_FALSE(base64Decode("Zg=a").has_value());  // padding inside
}

}  // namespace
}  // namespace stereonav::io
