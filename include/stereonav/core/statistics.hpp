#pragma once
// How sure a measured rate is: the Wilson score interval of a binomial proportion (better than the
// normal approximation near 0 and 1 and for small n, where the benchmarks' rates live).
#include <algorithm>
#include <cmath>

namespace stereonav {

struct Interval {
  double lo = 0, hi = 1;
};

/// The Wilson interval of `successes` out of `n` independent trials; z = 1.96 gives 95 %.
/// n = 0: the whole of [0, 1].
inline Interval wilsonInterval(long successes, long n, double z = 1.96) {
  if (n <= 0) return {};
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / (1 + z2 / nn);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace stereonav
