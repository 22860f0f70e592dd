#include "stereonav/sim/top_view.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace stereonav::sim {

cv::Point TopView::toPixel(double x_m, double y_m) const {
  return cv::Point(static_cast<int>(std::lround((x_m - x0_m) * px_per_m)),
                   image.rows - 1 - static_cast<int>(std::lround((y_m - y0_m) * px_per_m)));
}

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kCaptionScale = 0.4;
constexpr int kCaptionLinePx = 15;

/// `text` broken at spaces into lines at most `width_px` wide in the caption's font (a word wider
/// than that gets a line of its own).
std::vector<std::string> wrapped(const std::string& text, int width_px) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find(' ', at), text.size());
    const std::string word = text.substr(at, end - at);
    const std::string longer = line.empty() ? word : line + " " + word;
    int baseline = 0;
    if (!line.empty() && cv::getTextSize(longer, kFont, kCaptionScale, 1, &baseline).width > width_px) {
      lines.push_back(line);
      line = word;
    } else {
      line = longer;
    }
    at = end + 1;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

TopView drawTopView(const World& w, double px_per_m) {
  TopView view;
  view.px_per_m = px_per_m;
  const double margin = 0.5;
  const int cols = static_cast<int>(std::ceil((w.x_max_m - w.x_min_m + 2 * margin) * px_per_m));
  // The caption, wrapped to the image's width, gets a band of its own below the world's margin.
  const int caption_x = 10 + static_cast<int>(px_per_m) + 12;  // right of the scale bar
  const std::vector<std::string> caption_lines = wrapped(
      fmt::format("world '{}': red obstacles, orange tables, green ramps, yellow sills, {}", w.name,
                  w.people.empty() ? "violet ferrous objects (circle: where their field exceeds 10% of the earth's)"
                                   : "violet ferrous objects (circle: field > 10% of the earth's); blue: people, their walks dashed"),
      std::max(40, cols - caption_x - 6));
  const int band_px = kCaptionLinePx * static_cast<int>(caption_lines.size()) + 8;
  view.x0_m = w.x_min_m - margin;
  view.y0_m = w.y_min_m - margin - band_px / px_per_m;
  const int rows = static_cast<int>(std::ceil((w.y_max_m - w.y_min_m + 2 * margin) * px_per_m)) + band_px + 44;
  view.image = cv::Mat(rows, cols, CV_8UC3, cv::Scalar(60, 60, 60));
  cv::rectangle(view.image, view.toPixel(w.x_min_m, w.y_max_m), view.toPixel(w.x_max_m, w.y_min_m),
                cv::Scalar(225, 225, 225), cv::FILLED);
  for (double x = std::ceil(w.x_min_m); x <= w.x_max_m; x += 1.0)
    cv::line(view.image, view.toPixel(x, w.y_min_m), view.toPixel(x, w.y_max_m), cv::Scalar(200, 200, 200), 1);
  for (double y = std::ceil(w.y_min_m); y <= w.y_max_m; y += 1.0)
    cv::line(view.image, view.toPixel(w.x_min_m, y), view.toPixel(w.x_max_m, y), cv::Scalar(200, 200, 200), 1);
  for (const WorldObject& o : w.objects) {
    if (o.magnetic) {
      // Where the disturbance exceeds 10 % of the earth field: (radius / r)^3 * strength > 0.1.
      const double reach = o.magnetic->radius_m * std::cbrt(o.magnetic->strength / 0.1);
      cv::circle(view.image, view.toPixel(o.centre.x(), o.centre.y()), static_cast<int>(reach * px_per_m),
                 cv::Scalar(200, 120, 255), 1, cv::LINE_AA);
    }
  }
  for (const WorldObject& o : w.objects) {
    std::vector<cv::Point> poly;
    for (const auto& p : o.footprint) poly.push_back(view.toPixel(p.x(), p.y()));
    cv::Scalar colour(40, 40, 200);  // obstacles: red
    if (o.kind == "ramp") colour = cv::Scalar(60, 170, 60);
    else if (o.kind == "sill") colour = cv::Scalar(60, 200, 200);
    else if (o.kind == "table") colour = cv::Scalar(40, 110, 200);
    else if (o.magnetic) colour = cv::Scalar(160, 40, 160);
    cv::fillConvexPoly(view.image, poly, colour, cv::LINE_AA);
    if (o.kind == "table") cv::polylines(view.image, poly, true, cv::Scalar(20, 60, 120), 2, cv::LINE_AA);
    cv::putText(view.image, fmt::format("{} {:.2f} m", o.label, o.height_m),
                view.toPixel(o.centre.x(), o.centre.y()) + cv::Point(-30, -8), cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  }
  // People: the loop walked (dashed) and the person where the walk starts, with the speed.
  const cv::Scalar person_colour(150, 60, 20);
  for (const Person& p : w.people) {
    const std::size_t legs = p.path.size() == 2 ? 1 : p.path.size();  // two points: walked to and fro
    for (std::size_t k = 0; k < legs; ++k) {
      const Eigen::Vector2d a = p.path[k], b = p.path[(k + 1) % p.path.size()];
      const double leg = (b - a).norm();
      for (double s = 0; s < leg; s += 0.2) {
        const Eigen::Vector2d q0 = a + (s / leg) * (b - a), q1 = a + (std::min(s + 0.1, leg) / leg) * (b - a);
        cv::line(view.image, view.toPixel(q0.x(), q0.y()), view.toPixel(q1.x(), q1.y()), person_colour, 1, cv::LINE_AA);
      }
    }
    const Eigen::Vector2d at = p.positionAt(0);
    cv::circle(view.image, view.toPixel(at.x(), at.y()), static_cast<int>(p.radius_m * px_per_m), person_colour, 2, cv::LINE_AA);
    cv::putText(view.image, fmt::format("{} {:.1f} m/s", p.label, p.speed_mps), view.toPixel(at.x(), at.y()) + cv::Point(-30, -14),
                cv::FONT_HERSHEY_SIMPLEX, 0.35, person_colour, 1, cv::LINE_AA);
  }
  const cv::Point s = view.toPixel(w.start.x_m, w.start.y_m);
  cv::circle(view.image, s, 6, cv::Scalar(200, 90, 0), cv::FILLED, cv::LINE_AA);
  cv::arrowedLine(view.image, s,
                  view.toPixel(w.start.x_m + 0.5 * std::cos(w.start.yaw_rad), w.start.y_m + 0.5 * std::sin(w.start.yaw_rad)),
                  cv::Scalar(200, 90, 0), 2, cv::LINE_AA, 0, 0.3);
  const cv::Point g = view.toPixel(w.goal.x(), w.goal.y());
  cv::drawMarker(view.image, g, cv::Scalar(0, 160, 0), cv::MARKER_CROSS, 16, 3, cv::LINE_AA);
  cv::putText(view.image, "start", s + cv::Point(8, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(200, 90, 0), 1, cv::LINE_AA);
  cv::putText(view.image, "goal", g + cv::Point(10, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 120, 0), 1, cv::LINE_AA);
  // Scale bar and caption in the band along the bottom.
  const int first_baseline = rows - band_px + kCaptionLinePx - 2;
  const cv::Point bar0(10, first_baseline - 4), bar1(10 + static_cast<int>(px_per_m), first_baseline - 4);
  cv::line(view.image, bar0, bar1, cv::Scalar(255, 255, 255), 3);
  cv::putText(view.image, "1 m", bar0 + cv::Point(0, kCaptionLinePx), kFont, kCaptionScale, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  for (std::size_t k = 0; k < caption_lines.size(); ++k) {
    cv::putText(view.image, caption_lines[k], cv::Point(caption_x, first_baseline + kCaptionLinePx * static_cast<int>(k)), kFont,
                kCaptionScale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return view;
}

}  // namespace stereonav::sim
