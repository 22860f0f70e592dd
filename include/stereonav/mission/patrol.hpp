#pragma once
// A long run (soak, docs/soak.md): one mission that drives goal after goal in the simulator for a
// simulated hour and more, sampled every simulated minute against the truth: the process's resident
// memory, the stack's cycle time, the positioning error, the legs reached. What `stereonav soak`
// runs and writes.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "stereonav/mission/simulated_mission.hpp"

namespace stereonav::mission {

/// Where a patrol goes: round and round a loop of waypoints, or to random goals drawn from `seed`:
/// reachable, at least `min_leg_m` from the last one, and `clearance_m` clear of every obstacle (a
/// goal squeezed between two pieces of furniture lies inside the planner's safety margin, where the
/// arcs never go; the random worlds keep their goals as clear).
struct PatrolGoals {
  std::vector<Eigen::Vector2d> waypoints;  ///< world [m]; empty: random goals
  int count = 0;                           ///< random goals: this many legs, then the patrol ends (0: until the duration)
  std::uint64_t seed = 1;
  double min_leg_m = 2.0;
  double clearance_m = 0.45;
};

/// "random", "random:N" or "X,Y;X,Y;..." (a loop of waypoints in world metres). Throws Error naming `flag`.
PatrolGoals parsePatrolGoals(const std::string& text, std::uint64_t seed, const char* flag = "--goals");

/// "7200", "7200s", "120min" or "2h" -> seconds (> 0, at most 30 days). Throws Error naming `flag`.
double parseDurationSeconds(const std::string& text, const char* flag = "--duration");

struct PatrolOptions {
  PatrolGoals goals;
  double duration_s = 7200;     ///< simulated; the patrol stops at the first cycle past it
  double sample_period_s = 60;  ///< simulated
  void validate() const;
};

/// `patrol` validated, and each of its waypoints a free spot of `world` (Error naming --goals).
void checkPatrol(const sim::World& world, const PatrolOptions& patrol);

/// The patrol over one sample period (the first starts after the calibration turn).
struct PatrolSample {
  double time_s = 0;  ///< simulated, at the period's end
  double wall_s = 0;  ///< since the patrol began
  int legs_reached = 0;
  double distance_m = 0;      ///< true distance driven so far
  double est_error_m = 0;     ///< estimated vs true position at the period's end
  double heading_error_deg = 0;
  double mean_cycle_ms = 0, worst_cycle_ms = 0;  ///< the stack's own time per driving cycle in the period
  int cycles = 0;
  double rss_mb = 0;  ///< the process's resident memory at the period's end (-1 where unknown)
  long long map_fixes = 0;  ///< positions fixed on the world grid so far (map_registration.hpp)
};

/// One goal of the patrol.
struct PatrolLeg {
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
  double start_s = 0, end_s = 0;
  bool reached = false;      ///< by the estimate (the robot stopped there)
  double goal_error_m = 0;   ///< true distance from the goal where it stopped (or at the patrol's end)
  double est_error_m = 0;    ///< estimated vs true position there
  double path_m = 0;         ///< true distance driven on the leg
  std::optional<double> shortest_m;
  bool success(double threshold_m = 0.2) const { return reached && goal_error_m <= threshold_m + 1e-9; }
};

struct PatrolOutcome {
  MissionOutcome mission;  ///< the whole patrol as one mission: its end and why
  std::vector<PatrolSample> samples;
  std::vector<PatrolLeg> legs;
  double duration_s = 0;  ///< asked for
  bool completed = false; ///< the patrol ended itself (its duration, or its legs), not a stop from outside
  std::vector<TrackRow> last_leg;  ///< the last leg's cycles (the truth beside the estimate): kept for its map
  std::shared_ptr<const mapping::WorldGrid> world_grid;  ///< as the patrol left it
  /// Ended as asked (the duration, or the legs asked for), with no collision and no leg lost: every
  /// leg stopped within `lost_m` of its goal in truth (the goal threshold is on the estimate, so a
  /// leg may stop a positioning error beyond it; legs.csv counts those within 0.2 m apart).
  bool passed(double lost_m = 0.4) const;
  /// Legs that stopped within `threshold_m` of their goal in truth.
  int legsSucceeded(double threshold_m = 0.2) const;
  std::string verdict(double lost_m = 0.4) const;  ///< "passed", or the first reason it did not
};

/// Summary figures of a patrol's samples (docs/soak.md: the bars).
struct PatrolTrend {
  double rss_first_mb = 0, rss_last_mb = 0, rss_growth_pct = 0;  ///< from the first sample to the last
  double cycle_first_ms = 0, cycle_last_ms = 0, cycle_change_pct = 0;  ///< means of the first and last `window_s`
  double max_est_error_m = 0, max_heading_error_deg = 0;
  double window_s = 600;
};
PatrolTrend patrolTrend(const std::vector<PatrolSample>& samples, double window_s = 600);

/// Called on the mission's thread after each sample.
using PatrolProgress = std::function<void(const PatrolSample& sample, double duration_s)>;

/// Runs the patrol from the world's start. `options` are the mission's (wait_for_goals and the
/// survive layer's time limit are set here); `run` as for simulateMission. The patrol steers the
/// mission through run.control (one of its own where none is given); a stop through it from
/// elsewhere (Ctrl-C) ends the patrol early, its report still written.
PatrolOutcome runPatrol(const sim::World& world, const behavior::MissionOptions& options, const PatrolOptions& patrol,
                        SimulatedMissionOptions run, const PatrolProgress& progress = {});

/// Writes DIR/samples.csv, legs.csv, summary.json, soak.png (memory, cycle time and positioning
/// error over time) and map.png (the world grid at the end, the last leg's tracks), each atomically.
void writePatrolReport(const std::filesystem::path& dir, const PatrolOutcome& patrol, const sim::World& world,
                       std::uint64_t seed, const std::string& estimator);

}  // namespace stereonav::mission
