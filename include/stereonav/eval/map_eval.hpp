#pragma once
// Mapping against ground truth (map-eval): local grids of frames rendered from random free poses,
// cell by cell against the simulator's true traversability (§III.C, §IV.A).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "stereonav/perception/frame_pipeline.hpp"

namespace stereonav::eval {

struct MapEvalOptions {
  int poses = 8, seeds = 3;
  std::uint64_t first_seed = 1;
  double tilt_deg = 30, max_pan_deg = 30;
  perception::FramePipelineOptions pipeline;
  void validate() const;
};

/// Cell counts over the window's cells within range ahead and inside the world.
struct MapTally {
  long frames = 0, cells = 0, unknown = 0, visible = 0, visible_unknown = 0;
  long obstacles = 0, found = 0, found_obstacle = 0, found_exact = 0;  ///< visible true obstacle cells; made
                                                                     ///< impassable; by obstacle evidence; marked Obstacle
  long missed_as_passable = 0;  ///< visible true obstacle cells the map calls Passable (the dangerous misses)
  long obstacles_left_view = 0, found_left_view = 0;  ///< the same with "visible" in the left view alone
  long free = 0, false_obstacles = 0, false_exact = 0;  ///< visible known free cells; Obstacle with no true obstacle near; at all
  /// Visible true obstacle cells under a low top (sim::underLowTop), counted in `obstacles` with the
  /// rest; made impassable; called Passable; and those whose top was not in view, and made impassable.
  long low_tops = 0, low_tops_found = 0, low_tops_passable = 0, low_tops_unseen = 0, low_tops_unseen_found = 0;
  perception::StageTimes time_sum;
  std::vector<std::string> miss_rows;  ///< misses.csv: one row per missed cell
  void add(const MapTally& o) {
    miss_rows.insert(miss_rows.end(), o.miss_rows.begin(), o.miss_rows.end());
    frames += o.frames, cells += o.cells, unknown += o.unknown, visible += o.visible, visible_unknown += o.visible_unknown;
    obstacles += o.obstacles, found += o.found, found_obstacle += o.found_obstacle, found_exact += o.found_exact;
    low_tops += o.low_tops, low_tops_found += o.low_tops_found, low_tops_passable += o.low_tops_passable;
    low_tops_unseen += o.low_tops_unseen, low_tops_unseen_found += o.low_tops_unseen_found;
    missed_as_passable += o.missed_as_passable, obstacles_left_view += o.obstacles_left_view,
    found_left_view += o.found_left_view, free += o.free, false_obstacles += o.false_obstacles, false_exact += o.false_exact;
    time_sum += o.time_sum;
  }
  static double ratio(long a, long b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : NAN; }
  double recall() const { return ratio(found, obstacles); }
  /// Recall over the cells whose obstacle was in view (without the low tops' cells whose top was not).
  double recallTopsInView() const { return ratio(found - low_tops_unseen_found, obstacles - low_tops_unseen); }
  long misses() const { return obstacles - found; }
  double falseRate() const { return ratio(false_obstacles, free); }
  double unknownShare() const { return ratio(unknown, cells); }
};

/// Every pose and seed of one world (a built-in name, a file, random:SEED).
MapTally evaluateMapWorld(const std::string& world, const MapEvalOptions& options);

/// The tally as one JSON object (docs/formats.md, map-eval's summary.json).
std::string mapTallyJson(const MapTally& tally);

/// Writes DIR/summary.json (all worlds, then per world) and DIR/misses.csv, each atomically.
void writeMapEvalReport(const std::filesystem::path& dir, const MapTally& total,
                        const std::vector<std::pair<std::string, MapTally>>& per_world);

}  // namespace stereonav::eval
