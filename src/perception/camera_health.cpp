#include "stereonav/perception/camera_health.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace stereonav::perception {
namespace {

/// Calls f(grey) for every 4th pixel of every 4th row: what the health tests look at.
template <typename F>
void forEachSample(const ImageU8& image, F&& f) {
  constexpr int kStep = 4;
  for (int v = 0; v < image.height(); v += kStep) {
    const std::uint8_t* row = image.row(v);
    for (int u = 0; u < image.width(); u += kStep) f(row[u]);
  }
}

}  // namespace

double greySpread(const ImageU8& image) {
  double sum = 0, sum2 = 0;
  long long n = 0;
  forEachSample(image, [&](double g) {
    sum += g;
    sum2 += g * g;
    ++n;
  });
  if (n == 0) return 0.0;
  const double mean = sum / static_cast<double>(n);
  return std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
}

double saturatedShare(const ImageU8& image) {
  long long clipped = 0, n = 0;
  forEachSample(image, [&](std::uint8_t g) {
    clipped += g >= kSaturatedGrey;
    ++n;
  });
  return n == 0 ? 0.0 : static_cast<double>(clipped) / static_cast<double>(n);
}

}  // namespace stereonav::perception
