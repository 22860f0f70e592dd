#include "stereonav/viz/map_view.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace stereonav::viz {
namespace {

using mapping::CellClass;

const cv::Scalar kPassable(60, 170, 40), kObstacle(20, 20, 190), kBlocked(90, 90, 235), kUnknown(40, 215, 235);
const cv::Scalar kFrontier(40, 150, 235);  // orange: seen free, unseen space right behind
const cv::Scalar kArcFeasible(120, 255, 120), kArcInfeasible(40, 40, 255), kArcChosen(255, 255, 255);

cv::Scalar colourOf(CellClass c) {
  switch (c) {
    case CellClass::kPassable: return kPassable;
    case CellClass::kObstacle: return kObstacle;
    case CellClass::kBlocked: return kBlocked;
    case CellClass::kFrontier: return kFrontier;
    default: return kUnknown;
  }
}

/// The legend's entries, laid out left to right and wrapped to the picture's width.
struct LegendEntry {
  std::optional<cv::Scalar> colour;  ///< a swatch before the text, or none
  std::string text;
};
constexpr int kLegendRowPx = 18, kLegendMarginPx = 6;

int legendWidth(const LegendEntry& e) {
  int baseline = 0;
  const int text = cv::getTextSize(e.text, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width;
  return (e.colour ? 16 : 0) + text + 10;
}

/// Rows the entries take at `width_px`; with `img`, draws them from `top_px` down.
int layOutLegend(const std::vector<LegendEntry>& entries, int width_px, cv::Mat* img = nullptr, int top_px = 0) {
  int x = kLegendMarginPx, rows = 1;
  for (const LegendEntry& e : entries) {
    const int w = legendWidth(e);
    if (x > kLegendMarginPx && x + w > width_px) x = kLegendMarginPx, ++rows;
    if (img) {
      const int y = top_px + rows * kLegendRowPx;
      if (e.colour) cv::rectangle(*img, cv::Rect(x, y - 10, 12, 12), *e.colour, cv::FILLED);
      cv::putText(*img, e.text, {x + (e.colour ? 16 : 0), y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {230, 230, 230}, 1, cv::LINE_AA);
    }
    x += w;
  }
  return rows;
}

}  // namespace

cv::Mat drawLocalMap(const mapping::TerrainMap& map, const LocalMapPicture& what) {
  const mapping::GridGeometry& g = map.geometry;
  const int s = what.px_per_cell;
  const std::vector<LegendEntry> entries = {
      {kPassable, "passable"},   {kObstacle, "obstacle"},       {kBlocked, "mask"},       {kUnknown, "unknown"},
      {kFrontier, "frontier"},   {kArcFeasible, "feasible"},    {kArcInfeasible, "infeasible"},
      {kArcChosen, "chosen"},    {std::nullopt, fmt::format("{:.0f} cm cells", g.cell_m * 100)}};
  const int legend = layOutLegend(entries, g.rows * s) * kLegendRowPx + 8;
  cv::Mat img(g.cols * s + legend, g.rows * s, CV_8UC3, cv::Scalar(30, 30, 30));
  // Level-frame metres -> pixels: forward is up, left is left.
  auto toPixel = [&](double x_m, double y_m) {
    return cv::Point2d((g.y_min_m + g.rows * g.cell_m - y_m) / g.cell_m * s, (g.x_min_m + g.cols * g.cell_m - x_m) / g.cell_m * s);
  };
  for (int j = 0; j < g.rows; ++j)
    for (int i = 0; i < g.cols; ++i) {
      const cv::Rect r((g.rows - 1 - j) * s, (g.cols - 1 - i) * s, s, s);
      const CellClass c = map.at(i, j);
      cv::rectangle(img, r, colourOf(c), cv::FILLED);
      cv::rectangle(img, r, cv::Scalar(25, 25, 25), 1);
      if (c == CellClass::kObstacle) cv::circle(img, (r.tl() + r.br()) / 2, std::max(1, s / 6), {0, 0, 0}, cv::FILLED);
    }
  if (what.planner && what.plan) {
    const auto& arcs = what.planner->arcs();
    auto drawArc = [&](std::size_t a, const cv::Scalar& colour, int thickness) {
      std::vector<cv::Point> pts;
      for (double t = 0; t <= 1.0 + 1e-9; t += 0.02) {
        const Pose2 p = arcs[a].poseAt(t * arcs[a].length_m);
        const cv::Point2d q = toPixel(p.x_m, p.y_m);
        pts.emplace_back(static_cast<int>(std::lround(q.x)), static_cast<int>(std::lround(q.y)));
      }
      cv::polylines(img, pts, false, colour, thickness, cv::LINE_AA);
    };
    for (std::size_t a = 0; a < arcs.size(); ++a)
      if (static_cast<int>(a) != what.plan->chosen)
        drawArc(a, what.plan->verdicts[a].feasible ? kArcFeasible : kArcInfeasible, 1);
    if (what.plan->chosen >= 0) drawArc(static_cast<std::size_t>(what.plan->chosen), kArcChosen, 3);
  }
  // The robot's body (30 x 30 cm around the wheel axis) and its heading.
  const cv::Point2d a = toPixel(0.15, 0.15), b = toPixel(-0.15, -0.15);
  cv::rectangle(img, cv::Rect(cv::Point(a), cv::Point(b)), {255, 160, 40}, 2);
  if (what.goal_level_m) {
    const Eigen::Vector2d goal = *what.goal_level_m;
    const cv::Point2d p = toPixel(goal.x(), goal.y());
    const cv::Rect2d inside(0, 0, g.rows * s, g.cols * s);
    if (inside.contains(p)) {
      cv::drawMarker(img, cv::Point(p), {255, 0, 255}, cv::MARKER_STAR, 2 * s, 2);
    } else {  // an arrow from the robot towards it, ending at the window's edge
      const Eigen::Vector2d dir = goal.normalized();
      const double reach = std::min(g.x_min_m + g.cols * g.cell_m - 0.1, std::abs(g.y_min_m) - 0.1);
      cv::arrowedLine(img, cv::Point(toPixel(0, 0)), cv::Point(toPixel(reach * dir.x(), reach * dir.y())), {255, 0, 255}, 2,
                      cv::LINE_AA, 0, 0.05);
    }
  }
  layOutLegend(entries, g.rows * s, &img, g.cols * s);
  return img;
}

namespace {
/// World metres -> picture pixels, as sim::TopView::toPixel has it (the bottom row is y0), so the
/// grid and tracks land on the top view they are drawn over.
cv::Point toPicture(const WorldPicture& p, const Eigen::Vector2d& w) {
  return {static_cast<int>(std::lround((w.x() - p.x0_m) * p.px_per_m)),
          p.base.rows - 1 - static_cast<int>(std::lround((w.y() - p.y0_m) * p.px_per_m))};
}

/// World grid cell (i, j) filled in `colour` on `canvas` (pixels as `pic`'s).
void fillCell(cv::Mat& canvas, const WorldPicture& pic, const mapping::WorldGridOptions& o, int i, int j, const cv::Scalar& colour) {
  const double x = o.x_min_m + i * o.cell_m, y = o.y_min_m + j * o.cell_m;
  cv::rectangle(canvas, cv::Rect(toPicture(pic, {x, y + o.cell_m}), toPicture(pic, {x + o.cell_m, y})), colour, cv::FILLED);
}

void ensureCanvas(const mapping::WorldGridOptions& o, WorldPicture& pic) {
  if (!pic.base.empty()) return;
  pic.x0_m = o.x_min_m;
  pic.y0_m = o.y_min_m;
  pic.base = cv::Mat(static_cast<int>(std::ceil((o.y_max_m - o.y_min_m) * pic.px_per_m)),
                     static_cast<int>(std::ceil((o.x_max_m - o.x_min_m) * pic.px_per_m)), CV_8UC3, cv::Scalar(90, 90, 90));
}

/// Red (share 0) through yellow to green (share 1), BGR.
cv::Scalar redToGreen(double share) {
  const double s = std::clamp(share, 0.0, 1.0);
  return s < 0.5 ? cv::Scalar(0, 255 * 2 * s, 255) : cv::Scalar(0, 255, 255 * (2 - 2 * s));
}

}  // namespace

WorldPicture drawWorldClearance(const mapping::WorldGrid& grid, double body_height_m, WorldPicture pic) {
  const auto& o = grid.options();
  ensureCanvas(o, pic);
  cv::Mat overlay = pic.base.clone();
  for (int j = 0; j < grid.rows(); ++j)
    for (int i = 0; i < grid.cols(); ++i) {
      const double l = grid.logOdds(i, j);
      cv::Scalar colour;
      if (l > o.obstacle_threshold) {
        colour = cv::Scalar(0, 0, 120);
      } else if (l < o.free_threshold) {
        colour = redToGreen(std::min(grid.freeClearanceM(i, j), body_height_m) / body_height_m);
      } else {
        continue;
      }
      fillCell(overlay, pic, o, i, j, colour);
    }
  cv::addWeighted(overlay, 0.7, pic.base, 0.3, 0.0, pic.base);
  // The legend, top right: the scale from 0 to the body's height.
  const int w = 150, h = 14, x0 = pic.base.cols - w - 60, y0 = 30;
  if (x0 > 0 && pic.base.rows > y0 + h + 20) {
    for (int k = 0; k < w; ++k) cv::line(pic.base, {x0 + k, y0}, {x0 + k, y0 + h}, redToGreen(static_cast<double>(k) / (w - 1)));
    cv::putText(pic.base, fmt::format("seen free: 0 .. {:.2f} m", body_height_m), {x0, y0 + h + 14},
                cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return pic;
}

WorldPicture drawWorldGrid(const mapping::WorldGrid& grid, WorldPicture pic) {
  const auto& o = grid.options();
  ensureCanvas(o, pic);
  cv::Mat overlay = pic.base.clone();
  for (int j = 0; j < grid.rows(); ++j)
    for (int i = 0; i < grid.cols(); ++i) {
      const CellClass c = grid.classOf(i, j);
      if (c == CellClass::kUnknown && std::abs(grid.logOdds(i, j)) < 1e-6) continue;  // never seen
      fillCell(overlay, pic, o, i, j, colourOf(c));
    }
  cv::addWeighted(overlay, 0.6, pic.base, 0.4, 0.0, pic.base);
  return pic;
}

void drawTrack(WorldPicture& picture, const std::vector<Eigen::Vector2d>& track, const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> pts;
  pts.reserve(track.size());
  for (const auto& w : track) pts.push_back(toPicture(picture, w));
  if (pts.size() >= 2) cv::polylines(picture.base, pts, false, colour, thickness, cv::LINE_AA);
}

void drawMarker(WorldPicture& picture, const Eigen::Vector2d& where, const cv::Scalar& colour, int size_px) {
  cv::drawMarker(picture.base, toPicture(picture, where), colour, cv::MARKER_TILTED_CROSS, size_px, 2, cv::LINE_AA);
}

void drawDot(WorldPicture& picture, const Eigen::Vector2d& where, const cv::Scalar& colour, int radius_px) {
  cv::circle(picture.base, toPicture(picture, where), radius_px, colour, cv::FILLED, cv::LINE_AA);
}

}  // namespace stereonav::viz
