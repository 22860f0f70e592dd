#include "stereonav/core/error.hpp"

#include <gtest/gtest.h>

namespace stereonav {
namespace {

TEST(Error, IsAlwaysOneLine) {
  // A quoted value with a newline or another control character in it (found by fuzz_world: yaml-cpp's
  // "unknown escape character" message carried the raw character).
  EXPECT_STREQ(Error("world 'w.yaml' line 3: name: 'a\nb\tc\x01'").what(),
               "world 'w.yaml' line 3: name: 'a\\nb\\tc\\x01'");
  EXPECT_STREQ(Error(std::string("plain")).what(), "plain");
  EXPECT_STREQ(Error("caf\xc3\xa9").what(), "caf\xc3\xa9");  // UTF-8 stays as it is
}

}  // namespace
}  // namespace stereonav
