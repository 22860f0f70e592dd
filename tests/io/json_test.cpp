#include <gtest/gtest.h>

#include "stereonav/io/json.hpp"

namespace stereonav::io {
namespace {

TEST(Json, StringsAreQuotedAndEscaped) {
  EXPECT_EQ(jsonString("room"), "\"room\"");
  EXPECT_EQ(jsonString("a \"b\" c\\d"), "\"a \\\"b\\\" c\\\\d\"");
  EXPECT_EQ(jsonString("line\nnext\ttab"), "\"line\\nnext\\ttab\"");
  EXPECT_EQ(jsonString(std::string("\x01", 1)), "\"\\u0001\"");
  EXPECT_EQ(jsonString("Umlaut \xc3\xbc"), "\"Umlaut \xc3\xbc\"");  // UTF-8 passes as it is
  EXPECT_EQ(jsonString(""), "\"\"");
}

}  // namespace
}  // namespace stereonav::io
