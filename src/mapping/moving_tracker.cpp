#include "stereonav/mapping/moving_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "stereonav/core/validate.hpp"

namespace stereonav::mapping {
namespace {

/// Distance from p to the segment a-b.
double distanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

/// Grows the region of `seed` (already taken) over the cells within `reach` cells of a member that
/// `joins`: each is `take`n (after which it no longer joins) and every member `visit`ed. `stack` is scratch.
template <class Joins, class Take, class Visit>
void growRegion(const GridGeometry& g, int seed, int reach, std::vector<int>& stack, Joins joins, Take take, Visit visit) {
  stack.assign(1, seed);
  while (!stack.empty()) {
    const int cell = stack.back();
    stack.pop_back();
    visit(cell);
    const int i = g.col(cell), j = g.row(cell);
    for (int dj = -reach; dj <= reach; ++dj)
      for (int di = -reach; di <= reach; ++di) {
        if (!g.contains(i + di, j + dj)) continue;
        const int other = g.index(i + di, j + dj);
        if (!joins(other)) continue;
        take(other);
        stack.push_back(other);
      }
  }
}

/// The capsule a track covers at `time_s`: its last seen centre to its predicted one.
struct Capsule {
  Eigen::Vector2d a, b;
  double radius_m;
};

Capsule capsuleOf(const MovingTrack& t, double time_s, double horizon_s) {
  return {t.position_m, t.predicted(time_s - t.last_seen_s, horizon_s), t.radius_m};
}

/// Whether `local` (a frame seen from `robot`) saw floor over `share` of the capsule.
bool seenCleared(const Capsule& k, const TerrainMap& local, const Pose2& robot, double share) {
  const GridGeometry& g = local.geometry;
  const PlanarFrame frame(robot);
  // Sample the capsule at the cells' spacing in the world frame: a point outside the frame's window,
  // or in a cell it did not see, is not seen free.
  const double step = g.cell_m;
  const Eigen::Vector2d lo = k.a.cwiseMin(k.b).array() - k.radius_m, hi = k.a.cwiseMax(k.b).array() + k.radius_m;
  int inside = 0, free = 0;
  for (double y = lo.y(); y <= hi.y(); y += step)
    for (double x = lo.x(); x <= hi.x(); x += step) {
      const Eigen::Vector2d p(x, y);
      if (distanceToSegment(p, k.a, k.b) > k.radius_m) continue;
      ++inside;
      const Eigen::Vector2d l = frame.toLocal(p);
      const std::optional<int> cell = g.cellAt(l.x(), l.y());
      if (!cell) continue;
      const CellClass c = local.cls[*cell];
      free += c == CellClass::kPassable || c == CellClass::kFrontier;
    }
  return inside > 0 && free >= share * inside;
}

}  // namespace

void MovingTrackerOptions::validate() const {
  requireThat(seen_free_log_odds < 0, "moving_tracker.seen_free_log_odds", seen_free_log_odds, "< 0");
  requireThat(max_range_m > 0 && max_range_m <= 20, "moving_tracker.max_range_m", max_range_m, "in (0, 20] m");
  requireThat(min_cells >= 1, "moving_tracker.min_cells", min_cells, ">= 1");
  requireThat(min_near_cells >= 0, "moving_tracker.min_near_cells", min_near_cells, ">= 0");
  requireThat(gate_m > 0 && gate_m <= 5, "moving_tracker.gate_m", gate_m, "in (0, 5] m");
  requireThat(radius_m > 0 && radius_m <= 2, "moving_tracker.radius_m", radius_m, "in (0, 2] m");
  requireThat(horizon_s >= 0 && horizon_s <= 5, "moving_tracker.horizon_s", horizon_s, "in [0, 5] s");
  requireThat(max_speed_mps > 0 && max_speed_mps <= 10, "moving_tracker.max_speed_mps", max_speed_mps, "in (0, 10] m/s");
  requireThat(forget_s > 0 && forget_s <= 600, "moving_tracker.forget_s", forget_s, "in (0, 600] s");
  requireThat(forget_near_s >= forget_s && forget_near_s <= 600, "moving_tracker.forget_near_s", forget_near_s,
              "in [forget_s, 600] s");
  requireThat(near_m >= 0 && near_m <= 5, "moving_tracker.near_m", near_m, "in [0, 5] m");
  requireThat(cleared_share > 0 && cleared_share <= 1, "moving_tracker.cleared_share", cleared_share, "in (0, 1]");
  requireThat(recall_s >= 0 && recall_s <= 600, "moving_tracker.recall_s", recall_s, "in [0, 600] s");
  requireThat(recall_max_speed_mps >= 0, "moving_tracker.recall_max_speed_mps", recall_max_speed_mps, ">= 0");
  requireThat(max_known_share > 0 && max_known_share <= 1, "moving_tracker.max_known_share", max_known_share, "in (0, 1]");
}

Eigen::Vector2d MovingTrack::predicted(double dt_s, double horizon_s) const {
  return position_m + velocity_mps * std::clamp(dt_s, 0.0, horizon_s);
}

MovingTracker::MovingTracker(const MovingTrackerOptions& options) : options_(options) {
  options_.validate();
}

void MovingTracker::findBlobs(const TerrainMap& local, const Pose2& robot, const WorldGrid& grid) {
  const GridGeometry& g = local.geometry;
  const PlanarFrame frame(robot);
  blobs_.clear();
  // -2: nothing standing; -1: standing, appeared (on floor seen free), not yet in a blob; -3: standing
  // where the grid knows an obstacle or has not seen the floor free; -4: standing, out of range.
  label_.assign(static_cast<std::size_t>(g.size()), -2);
  const double range2 = options_.max_range_m * options_.max_range_m;
  for (int cell = 0; cell < g.size(); ++cell) {
    // What stands on the floor (a height above it, or hidden behind a hole in the disparity); a
    // slope, a sill or a table top's underside is terrain, not something walking.
    if (local.cls[cell] != CellClass::kObstacle || (local.cause[cell] != ObstacleCause::kObstacle && !inferred(local.cause[cell]))) {
      continue;
    }
    const Eigen::Vector2d c = g.centre(cell);
    if (c.squaredNorm() > range2) {
      label_[cell] = -4;
      continue;
    }
    const Eigen::Vector2d w = frame.toWorld(c);
    label_[cell] = grid.logOddsAt(w.x(), w.y()) <= options_.seen_free_log_odds ? -1 : -3;
  }
  // The frame's standing cells, 8-connected, and how many in each were known before (-3): an
  // appeared blob that is the small part of a known thing is its edge seen a little off.
  component_.assign(static_cast<std::size_t>(g.size()), -1);
  known_in_component_.clear();
  std::vector<int> stack, members;
  for (int seed = 0; seed < g.size(); ++seed) {
    if (label_[seed] == -2 || component_[seed] >= 0) continue;
    const int id = static_cast<int>(known_in_component_.size());
    known_in_component_.push_back(0);
    component_[seed] = id;
    growRegion(
        g, seed, 1, stack, [&](int c) { return label_[c] != -2 && component_[c] < 0; }, [&](int c) { component_[c] = id; },
        [&](int c) { known_in_component_[id] += label_[c] == -3; });
  }
  // The appeared cells in blobs: 8-connected with one-cell gaps bridged (a person's front seen as a
  // broken arc of cells).
  constexpr int kReach = 2;
  std::vector<int> touched;
  for (int seed = 0; seed < g.size(); ++seed) {
    if (label_[seed] != -1) continue;
    const int id = static_cast<int>(blobs_.size());
    label_[seed] = id;
    members.clear();
    growRegion(
        g, seed, kReach, stack, [&](int c) { return label_[c] == -1; }, [&](int c) { label_[c] = id; },
        [&](int c) { members.push_back(c); });
    MovingBlob b;
    b.cells = static_cast<int>(members.size());
    touched.clear();
    for (const int m : members) {
      b.centre_m += frame.toWorld(g.centre(m));
      b.near_cells += local.cause[m] == ObstacleCause::kNear;
      if (!inferred(local.cause[m])) b.top_m = std::max(b.top_m, local.top_m[m]);
      if (std::find(touched.begin(), touched.end(), component_[m]) == touched.end()) touched.push_back(component_[m]);
    }
    b.centre_m /= b.cells;
    for (const int m : members) b.extent_m = std::max(b.extent_m, (frame.toWorld(g.centre(m)) - b.centre_m).norm());
    for (const int c : touched) b.known_cells += known_in_component_[c];
    blobs_.push_back(b);
  }
  std::erase_if(blobs_, [&](const MovingBlob& b) {
    const bool big_enough = b.cells >= options_.min_cells || hasNearCells(b.near_cells, options_.min_near_cells);
    return !big_enough || b.known_cells > options_.max_known_share * (b.cells + b.known_cells);
  });
}

void MovingTracker::trace(const MovingTrack& t) {
  if (traces_.empty() || traces_.back().id < t.id) {  // ids grow: a new track's trace goes last
    if (traces_.size() == kMaxTraces) traces_.pop_front();
    traces_.push_back(MovingTrace{t.id, {}});
  }
  const auto it = std::find_if(traces_.rbegin(), traces_.rend(), [&](const MovingTrace& r) { return r.id == t.id; });
  if (it == traces_.rend()) return;  // dropped, being among the oldest
  if (it->seen_m.size() == kMaxTracePoints) it->seen_m.erase(it->seen_m.begin());
  it->seen_m.push_back(t.position_m);
}

const std::vector<MovingBlob>& MovingTracker::update(double time_s, const TerrainMap& local, const Pose2& robot,
                                                     const WorldGrid& grid) {
  if (!options_.enabled) {
    blobs_.clear();
    return blobs_;
  }
  findBlobs(local, robot, grid);
  // Greedy association, nearest pairs first.
  struct Pair {
    double distance_m;
    std::size_t track, blob;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const Eigen::Vector2d p = tracks_[t].predicted(time_s - tracks_[t].last_seen_s, options_.horizon_s);
    for (std::size_t b = 0; b < blobs_.size(); ++b) {
      const double d = (blobs_[b].centre_m - p).norm();
      if (d <= options_.gate_m) pairs.push_back({d, t, b});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.distance_m < y.distance_m || (x.distance_m == y.distance_m && (x.track < y.track || (x.track == y.track && x.blob < y.blob)));
  });
  std::vector<bool> track_taken(tracks_.size(), false), blob_taken(blobs_.size(), false);
  for (const Pair& p : pairs) {
    if (track_taken[p.track] || blob_taken[p.blob]) continue;
    track_taken[p.track] = blob_taken[p.blob] = true;
    MovingTrack& t = tracks_[p.track];
    const MovingBlob& b = blobs_[p.blob];
    const double dt = time_s - t.last_seen_s;
    if (dt > 1e-3) {
      const Eigen::Vector2d measured = (b.centre_m - t.position_m) / dt;
      Eigen::Vector2d v = t.sightings == 1 ? measured : 0.5 * (t.velocity_mps + measured);
      if (v.norm() > options_.max_speed_mps) v *= options_.max_speed_mps / v.norm();
      t.velocity_mps = v;
    }
    t.position_m = b.centre_m;
    t.radius_m = std::max(options_.radius_m, b.extent_m);
    t.last_seen_s = time_s;
    ++t.sightings;
    t.top_m = std::max(t.top_m, b.top_m);
    t.near_cells = std::max(t.near_cells, b.near_cells);
    t.last_seen_near = hasNearCells(b.near_cells, options_.min_near_cells);
    trace(t);
  }
  // Tracks not seen: kept while their place is out of sight, ended when it is seen free or they are old.
  std::vector<MovingTrack> kept;
  const Eigen::Vector2d here(robot.x_m, robot.y_m);
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const MovingTrack& k = tracks_[t];
    const Capsule c = capsuleOf(k, time_s, options_.horizon_s);
    const bool near = distanceToSegment(here, c.a, c.b) - c.radius_m < options_.near_m;
    const double age_s = time_s - k.last_seen_s;
    const bool cleared = !track_taken[t] && seenCleared(c, local, robot, options_.cleared_share);
    const bool old = !track_taken[t] && age_s > (near ? options_.forget_near_s : options_.forget_s);
    if (!cleared && !old) kept.push_back(k);
    else if (!cleared && options_.recall_s > 0 && k.velocity_mps.norm() < options_.recall_max_speed_mps) lost_.push_back(k);
  }
  tracks_ = std::move(kept);
  // The recalled: until they are old, seen gone, or seen again (a track near them).
  std::erase_if(lost_, [&](const MovingTrack& k) {
    const Capsule c{k.position_m, k.position_m, k.radius_m};
    return time_s - k.last_seen_s > options_.recall_s || seenCleared(c, local, robot, options_.cleared_share) ||
           std::any_of(tracks_.begin(), tracks_.end(),
                       [&](const MovingTrack& t) { return (t.position_m - k.position_m).norm() <= options_.gate_m; });
  });
  if (lost_.size() > kMaxLost) lost_.erase(lost_.begin(), lost_.end() - static_cast<std::ptrdiff_t>(kMaxLost));
  for (std::size_t b = 0; b < blobs_.size(); ++b) {
    if (blob_taken[b]) continue;
    MovingTrack t;
    t.id = next_id_++;
    t.position_m = blobs_[b].centre_m;
    t.radius_m = std::max(options_.radius_m, blobs_[b].extent_m);
    t.last_seen_s = time_s;
    t.sightings = 1;
    t.top_m = blobs_[b].top_m;
    t.near_cells = blobs_[b].near_cells;
    t.last_seen_near = hasNearCells(t.near_cells, options_.min_near_cells);
    tracks_.push_back(t);
    trace(t);
  }
  return blobs_;
}

void MovingTracker::stampInto(double time_s, const Pose2& robot, double keep_clear_m, TerrainMap& window) const {
  if (tracks_.empty()) return;
  const GridGeometry& g = window.geometry;
  const PlanarFrame frame(robot);
  for (const MovingTrack& t : tracks_) {
    const Capsule k = capsuleOf(t, time_s, options_.horizon_s);
    const Eigen::Vector2d a = frame.toLocal(k.a), b = frame.toLocal(k.b);
    // Something nearer than the floor in view: anywhere on its bearings between the robot and a.
    const bool cone = options_.near_cone && t.last_seen_near && a.squaredNorm() > 0;
    const auto inCone = [&](const Eigen::Vector2d& c) {
      const double s = std::clamp(c.dot(a) / a.squaredNorm(), 0.0, 1.0);
      return (c - s * a).norm() <= std::max(options_.radius_m, s * k.radius_m);
    };
    Eigen::Vector2d lo = a.cwiseMin(b).array() - k.radius_m, hi = a.cwiseMax(b).array() + k.radius_m;
    if (cone) lo = lo.cwiseMin(Eigen::Vector2d::Constant(-k.radius_m)), hi = hi.cwiseMax(Eigen::Vector2d::Constant(k.radius_m));
    const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() - g.x_min_m) / g.cell_m)));
    const int i1 = std::min(g.cols - 1, static_cast<int>(std::floor((hi.x() - g.x_min_m) / g.cell_m)));
    const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() - g.y_min_m) / g.cell_m)));
    const int j1 = std::min(g.rows - 1, static_cast<int>(std::floor((hi.y() - g.y_min_m) / g.cell_m)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Eigen::Vector2d c = g.centre(i, j);
        if (c.norm() < keep_clear_m || (distanceToSegment(c, a, b) > k.radius_m && !(cone && inCone(c)))) continue;
        const int cell = g.index(i, j);
        window.cls[cell] = CellClass::kObstacle;
        window.cause[cell] = ObstacleCause::kObstacle;
      }
  }
}

}  // namespace stereonav::mapping
