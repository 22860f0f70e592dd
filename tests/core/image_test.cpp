#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/image.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav {
namespace {

TEST(Image, RowsAreContiguousAndIndexedByColumnThenRow) {
  ImageU8 image(4, 3, 7);
  image(3, 2) = 9;
  EXPECT_EQ(image.row(2)[3], 9);
  EXPECT_EQ(image.data()[2 * 4 + 3], 9);
  EXPECT_TRUE(image.contains(3, 2));
  EXPECT_FALSE(image.contains(4, 2));
  EXPECT_EQ(image.size(), 12u);
}

TEST(Check, IsOnInReleaseBuilds) { EXPECT_THROW(STEREONAV_CHECK(1 + 1 == 3, "arithmetic"), InternalError); }

TEST(Validate, MessageNamesFieldValueAndRule) {
  try {
    requireInRange("prefilter_cap", 80, 1, 63);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "prefilter_cap = 80: must be in [1, 63]");
  }
}

}  // namespace
}  // namespace stereonav
