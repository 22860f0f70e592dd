#include <gtest/gtest.h>

#include "stereonav/core/statistics.hpp"

namespace stereonav {
namespace {

TEST(Statistics, WilsonIntervalMatchesTheFormulaAndStaysInsideZeroOne) {
  // 44 of 50: centre (0.88 + 1.96^2 / 100) / (1 + 1.96^2 / 50), half-width as in Wilson (1927).
  const Interval i = wilsonInterval(44, 50);
  EXPECT_NEAR(i.lo, 0.7619, 5e-4);
  EXPECT_NEAR(i.hi, 0.9438, 5e-4);
  const Interval all = wilsonInterval(50, 50);  // not [1, 1]: 50 successes do not prove 100 %
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  EXPECT_NEAR(all.lo, 0.9287, 5e-4);
  const Interval none = wilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_GT(none.hi, 0.25);
  const Interval empty = wilsonInterval(0, 0);
  EXPECT_DOUBLE_EQ(empty.lo, 0.0);
  EXPECT_DOUBLE_EQ(empty.hi, 1.0);
  // More trials, a narrower interval.
  EXPECT_LT(wilsonInterval(440, 500).hi - wilsonInterval(440, 500).lo, i.hi - i.lo);
}

}  // namespace
}  // namespace stereonav
