#include "stereonav/io/colormap.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "stereonav/io/image_io.hpp"

namespace stereonav::io {

ColourScale autoScale(const ImageF32& image, std::string_view unit) {
  std::vector<float> values;
  values.reserve(image.size());
  for (float v : image.pixels())
    if (std::isfinite(v)) values.push_back(v);
  if (values.empty()) return ColourScale{0.0f, 1.0f, unit};
  const auto at = [&](double q) {
    auto it = values.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(values.size() - 1));
    std::nth_element(values.begin(), it, values.end());
    return *it;
  };
  const float lo = at(0.01), hi = at(0.99);
  return ColourScale{lo, hi > lo ? hi : lo + 1.0f, unit};
}

cv::Mat colourise(const ImageF32& image, const ColourScale& scale) {
  const int legend_w = 90;
  const int w = image.width(), h = std::max(image.height(), 120);
  cv::Mat grey(image.height(), w, CV_8UC1);
  cv::Mat invalid(image.height(), w, CV_8UC1);
  const float span = scale.max_value - scale.min_value;
  for (int v = 0; v < image.height(); ++v) {
    const float* src = image.row(v);
    auto* g = grey.ptr<std::uint8_t>(v);
    auto* m = invalid.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      const bool ok = std::isfinite(src[u]);
      const float t = ok ? std::clamp((src[u] - scale.min_value) / span, 0.0f, 1.0f) : 0.0f;
      g[u] = static_cast<std::uint8_t>(std::lround(t * 255.0f));
      m[u] = ok ? 0 : 255;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), invalid);

  cv::Mat canvas(h, w + legend_w, CV_8UC3, cv::Scalar(40, 40, 40));
  colour.copyTo(canvas(cv::Rect(0, 0, w, image.height())));
  // Legend: a vertical bar from max (top) to min (bottom) with labelled ends and middle.
  const int bar_x = w + 10, bar_w = 16, top = 30, bottom = h - 14;
  cv::Mat ramp(bottom - top, 1, CV_8UC1);
  for (int i = 0; i < ramp.rows; ++i) {
    ramp.at<std::uint8_t>(i) = static_cast<std::uint8_t>(255 - (255 * i) / std::max(1, ramp.rows - 1));
  }
  cv::Mat ramp_colour;
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
  cv::resize(ramp_colour, ramp_colour, cv::Size(bar_w, ramp.rows), 0, 0, cv::INTER_NEAREST);
  ramp_colour.copyTo(canvas(cv::Rect(bar_x, top, bar_w, ramp.rows)));
  const auto label = [&](float value, int y) {
    cv::putText(canvas, fmt::format("{:.3g}", value), cv::Point(bar_x + bar_w + 4, y + 4), cv::FONT_HERSHEY_SIMPLEX,
                0.38, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  };
  label(scale.max_value, top);
  label(0.5f * (scale.min_value + scale.max_value), (top + bottom) / 2);
  label(scale.min_value, bottom);
  cv::putText(canvas, std::string(scale.unit), cv::Point(bar_x, 14), cv::FONT_HERSHEY_SIMPLEX, 0.38,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return canvas;
}

void writeColourisedPng(const std::filesystem::path& path, const ImageF32& image, const ColourScale& scale) {
  writePng(path, colourise(image, scale));
}

}  // namespace stereonav::io
