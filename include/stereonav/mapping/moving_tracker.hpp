#pragma once
// Beyond the paper (issue 19 §3): what moves, tracked over the mapped frames, so the robot keeps
// out of a person's way after the person has walked where the camera cannot see it.
//
// A frame's "appeared" cells are its obstacle cells of something standing (ObstacleCause kObstacle
// kHidden or kNear; not a slope, a sill or an overhang) where the world grid had seen free floor in
// several frames (a person walks where the robot has looked; a wall first seen is not one of them).
// They are grouped into blobs (8-connected cells, gaps of one cell bridged; a small blob is noise,
// unless something nearer than the nearest floor in view made it); a blob joined to more
// standing cells the grid already knew than it has itself is the edge of a wall or a box seen a
// little off, and is dropped. Each blob left is associated with the nearest track's predicted place
// (constant velocity) within a gate, or starts a track. A track that is not seen again is kept, not forgotten: a person who came within the
// camera's near limit (0.46 m at 128 disparities), or walked out of its 66 degree view, is still there.
// It ends when a frame sees free floor over most of its disc, or some seconds after its last
// sighting (more when it is near the robot); one that stood may then be recalled, to be looked at
// and not backed into, not planned on (recall_s).
//
// The planner gets each track as an obstacle: a capsule from the track's last seen place to where
// its velocity takes it over `horizon_s` (a person walking on, or stopped short of the robot: both
// are covered), stamped into the world grid's window before the robot mask grows it by the body.
#include <deque>
#include <vector>

#include <Eigen/Core>

#include "stereonav/core/pose.hpp"
#include "stereonav/mapping/terrain_map.hpp"
#include "stereonav/mapping/world_grid.hpp"

namespace stereonav::mapping {

struct MovingTrackerOptions {
  bool enabled = true;
  float seen_free_log_odds = kSeenFreeLogOdds;  ///< "seen free": world-grid log-odds at most this
  double max_range_m = 4.0;          ///< appeared cells farther from the robot are not tracked
  int min_cells = 4;                 ///< a smaller blob is noise (stereo noise makes blobs of 3)
  /// ... unless it has this many kNear cells: something nearer than the nearest floor in view casts
  /// its votes along that floor's one row of cells, a cell or two for a person at the view's edge
  /// (0 = no exception; behavior::watchForPeople(o, false) sets it).
  int min_near_cells = 2;
  double gate_m = 0.8;               ///< a blob this near a track's predicted place is that track
  double radius_m = 0.35;            ///< the least disc about a track's centre (a person's 0.25 m and a margin)
  double horizon_s = 0.6;            ///< how far ahead a track's velocity is followed
  double max_speed_mps = 2.0;        ///< a faster estimate is clamped (two blobs of different things)
  /// A track not seen for this long ends: `forget_near_s` while it lies within `near_m` of the robot
  /// (where the camera cannot see it and the body would hit it), `forget_s` farther off (in view it
  /// is seen gone; out of view it has walked on).
  double forget_s = 3.0;
  double forget_near_s = 10.0;
  double near_m = 1.0;
  double cleared_share = 0.6;        ///< a track ends when a frame sees this share of its disc as floor
  /// A track that ends by age, standing (slower than `recall_max_speed_mps`) and not seen gone, is
  /// recalled for `recall_s` (lost()): not planned on, but the mission looks there before it drives
  /// on (MissionOptions::look_at_lost_m), and a back-up can be kept from reversing into it
  /// (AvoidOptions::backup_checks_tracks). A person who stopped for the robot waits, where the
  /// camera no longer looks, for longer than any track is kept. 0 s = not recalled (what
  /// behavior::lookForStandingPeople(o, false) sets, without the back-up check).
  double recall_s = 60.0;
  double recall_max_speed_mps = 0.3;
  /// A blob is dropped when, of the frame's standing cells 8-connected to it, more than this share
  /// were known before (an obstacle in the grid, or floor not seen free): it is the edge of a wall or
  /// a box seen a little off, where the floor beside it had been seen free. 1: never dropped.
  double max_known_share = 0.5;
  /// Stamp a track last seen nearer than the floor in view (MovingTrack::last_seen_near) as the
  /// cone from it to the robot too (stampInto). Off by default (docs/planning.md, "The held-out
  /// crowd worlds"); behavior::nearCone turns it on.
  bool near_cone = false;
  void validate() const;
};

struct MovingTrack {
  int id = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  ///< world frame, where last seen (blob centre)
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  double radius_m = 0.0;      ///< the blob's extent about its centre, at least options.radius_m
  double last_seen_s = 0.0;
  int sightings = 0;
  float top_m = 0.0f;  ///< the highest MovingBlob::top_m of its sightings
  int near_cells = 0;  ///< the most MovingBlob::near_cells of its sightings
  /// Whether its last sighting was of something nearer than the floor in view (hasNearCells): it
  /// stands somewhere between the camera and where it is tracked, which is that floor's row.
  bool last_seen_near = false;
  /// Where the track is predicted `dt_s` after its last sighting (its velocity followed at most horizon_s).
  Eigen::Vector2d predicted(double dt_s, double horizon_s) const;
};

/// Where a track was seen, sighting by sighting (for pictures; at most kMaxTraces of them, each of at
/// most kMaxTracePoints, the oldest dropped first).
struct MovingTrace {
  int id = 0;
  std::vector<Eigen::Vector2d> seen_m;
};
inline constexpr std::size_t kMaxTraces = 256, kMaxTracePoints = 256, kMaxLost = 64;

/// One blob of a frame's appeared cells, in the world frame.
struct MovingBlob {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double extent_m = 0.0;  ///< the farthest cell centre from centre_m
  int cells = 0;
  int known_cells = 0;  ///< the standing cells connected to it that were known before (not appeared)
  int near_cells = 0;   ///< of its cells, those of cause kNear
  float top_m = 0.0f;   ///< the highest point seen above the ground in its cells (0: all inferred)
};

/// Whether `near_cells` (of a blob, or the most of a track's blobs) reach `min_near_cells` (> 0;
/// 0 = never) cells of something nearer than the floor in view (MovingTrackerOptions::min_near_cells).
inline bool hasNearCells(int near_cells, int min_near_cells) { return min_near_cells > 0 && near_cells >= min_near_cells; }

/// Whether a blob shows something standing: a point seen at least `min_top_m` above the floor, or
/// `min_near_cells` (> 0) cells of something nearer than the floor in view (kNear, no points). A blob
/// of kHidden holes alone is not: in the static worlds it is a box's shadow.
inline bool seenStanding(const MovingBlob& b, double min_top_m, int min_near_cells) {
  return b.top_m >= min_top_m || hasNearCells(b.near_cells, min_near_cells);
}

/// Whether any sighting of a track showed something standing (seenStanding of its blobs).
inline bool seenStanding(const MovingTrack& t, double min_top_m, int min_near_cells) {
  return t.top_m >= min_top_m || hasNearCells(t.near_cells, min_near_cells);
}

class MovingTracker {
 public:
  explicit MovingTracker(const MovingTrackerOptions& options = {});

  /// One mapped frame, before it is fused into `grid`: `local` is the frame's terrain map in the
  /// level frame of `robot`. Returns the blobs it found (for observers and tests).
  const std::vector<MovingBlob>& update(double time_s, const TerrainMap& local, const Pose2& robot, const WorldGrid& grid);

  /// Stamps every track, as predicted at `time_s`, into `window` (the level frame of `robot`) as
  /// obstacle cells; with `options.near_cone`, one last seen nearer than the floor in view
  /// (MovingTrack::last_seen_near) also as the cone from it to the robot, narrowing to
  /// `options.radius_m`: only its bearing is known.
  /// Cells within `keep_clear_m` of the robot are left as they are: the body and the
  /// mask's reach about it (a stamp there, grown by the mask, would block every arc where it starts).
  void stampInto(double time_s, const Pose2& robot, double keep_clear_m, TerrainMap& window) const;

  /// The blobs of a frame's appeared cells, as update() finds them, the tracks left as they are (a
  /// frame looked at between the paces, MissionOptions::watch_between_paces). On or off alike.
  const std::vector<MovingBlob>& blobsOf(const TerrainMap& local, const Pose2& robot, const WorldGrid& grid) {
    findBlobs(local, robot, grid);
    return blobs_;
  }

  const std::vector<MovingTrack>& tracks() const { return tracks_; }
  /// The tracks recalled after they ended (MovingTrackerOptions::recall_s), at most kMaxLost of them.
  const std::vector<MovingTrack>& lost() const { return lost_; }
  const std::deque<MovingTrace>& traces() const { return traces_; }
  int tracksStarted() const { return next_id_; }

 private:
  void findBlobs(const TerrainMap& local, const Pose2& robot, const WorldGrid& grid);
  void trace(const MovingTrack& t);

  MovingTrackerOptions options_;
  std::vector<MovingTrack> tracks_;
  std::vector<MovingTrack> lost_;
  std::vector<MovingBlob> blobs_;
  std::deque<MovingTrace> traces_;
  std::vector<int> label_;  ///< per local cell: its blob, or what it is before it joins one (scratch)
  std::vector<int> component_;  ///< per local cell: its 8-connected component of standing cells (scratch)
  std::vector<int> known_in_component_;  ///< per component: its cells known before (scratch)
  int next_id_ = 0;
};

}  // namespace stereonav::mapping
