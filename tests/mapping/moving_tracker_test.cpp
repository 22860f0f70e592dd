// The moving-obstacle tracker: blobs on floor seen free start tracks, their velocity is followed, and
// a track is kept while its place is out of sight and ended when that place is seen free.
#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/mapping/moving_tracker.hpp"
#include "stereonav/mapping/world_grid.hpp"
#include "seen_floor.hpp"

namespace stereonav::mapping {
namespace {

const GridGeometry kGrid = WindowOptions{}.geometry();
const Eigen::Vector3d kCamera(0.1, 0.06, 0.5);
const Pose2 kRobot{0.0, 0.0, 0.0};

/// A local map that sees the floor from x_seen_from on, with obstacle cells in a 0.3 m square about `at`.
TerrainMap frame(std::optional<Eigen::Vector2d> at, double x_seen_from = 0.5) {
  TerrainMap m = floorSeenFrom(kGrid, x_seen_from);
  if (at)
    for (int cell = 0; cell < kGrid.size(); ++cell) {
      if ((kGrid.centre(cell) - *at).cwiseAbs().maxCoeff() > 0.15) continue;
      m.cls[cell] = CellClass::kObstacle;
      m.cause[cell] = ObstacleCause::kObstacle;
      m.top_m[cell] = 1.7f;
    }
  return m;
}

/// The tracker on, with its default options.
MovingTrackerOptions on() {
  MovingTrackerOptions o;
  o.enabled = true;
  return o;
}

/// Forgotten after 2 s, or 5 s within a metre of the robot.
MovingTrackerOptions quickToForget() {
  MovingTrackerOptions o = on();
  o.forget_s = 2.0;
  o.forget_near_s = 5.0;
  return o;
}

/// The same, and a track that ends by age standing recalled for `recall_s`.
MovingTrackerOptions recalling(double recall_s) {
  MovingTrackerOptions o = quickToForget();
  o.recall_s = recall_s;
  return o;
}

/// A world grid that has seen the floor ahead free in five frames.
WorldGrid seenFree() {
  WorldGrid grid;
  for (int k = 0; k < 5; ++k) grid.integrate(frame(std::nullopt), kRobot, kCamera);
  return grid;
}

/// Two obstacle cells of `cause` on the nearest floor row in view, at (0.85, 0.35) and (0.85, 0.45):
/// with kNear, a person at the view's left edge nearer than that floor, the columns it hides voting
/// for that floor's cells.
TerrainMap twoCells(ObstacleCause cause) {
  TerrainMap m = frame(std::nullopt);
  for (const Eigen::Vector2d& at : {Eigen::Vector2d(0.85, 0.35), Eigen::Vector2d(0.85, 0.45)}) {
    const int cell = *kGrid.cellAt(at.x(), at.y());
    m.cls[cell] = CellClass::kObstacle;
    m.cause[cell] = cause;
  }
  return m;
}

TEST(MovingTracker, SomethingOnFloorSeenFreeStartsATrackAndAFirstSeenWallDoesNot) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(on());
  const auto& blobs = tracker.update(1.0, frame(Eigen::Vector2d(1.5, 0.0)), kRobot, grid);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].centre_m.x(), 1.5, 0.06);
  EXPECT_FLOAT_EQ(blobs[0].top_m, 1.7f);  // the highest point seen standing in it
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_FLOAT_EQ(tracker.tracks()[0].top_m, 1.7f);
  EXPECT_TRUE(seenStanding(tracker.tracks()[0], 0.1, 2));
  // The same beyond what the grid has seen (x > 3.0 m is outside the window, so never seen free).
  WorldGrid unseen;
  MovingTracker other(on());
  EXPECT_TRUE(other.update(1.0, frame(Eigen::Vector2d(1.5, 0.0)), kRobot, unseen).empty());
  EXPECT_TRUE(other.tracks().empty());
}

TEST(MovingTracker, SomethingNearerThanTheFloorInViewStartsATrackFromTwoCells) {
  // A person at the view's left edge, nearer than the nearest ground in view: the columns it hides
  // vote for two cells of that ground (cause kNear), too few for anything else to be a blob.
  const WorldGrid grid = seenFree();
  MovingTrackerOptions near = on();
  near.min_near_cells = 2;  // the default
  MovingTracker tracker(near);
  const auto& blobs = tracker.update(1.0, twoCells(ObstacleCause::kNear), kRobot, grid);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].near_cells, 2);
  EXPECT_NEAR(blobs[0].centre_m.y(), 0.40, 0.06);
  EXPECT_EQ(tracker.tracks().size(), 1u);
  // The same two cells behind an ordinary hole, or with the exception turned off: noise.
  MovingTracker hidden(near);
  EXPECT_TRUE(hidden.update(1.0, twoCells(ObstacleCause::kHidden), kRobot, grid).empty());
  MovingTrackerOptions no_exception = on();
  no_exception.min_near_cells = 0;  // as behavior::watchForPeople(o, false) has it
  MovingTracker off(no_exception);
  EXPECT_TRUE(off.update(1.0, twoCells(ObstacleCause::kNear), kRobot, grid).empty());
}

TEST(MovingTracker, SomethingLastSeenNearerThanTheFloorInViewCanBeStampedAllTheWayToTheRobot) {
  // Tracked on the nearest floor in view (0.85, 0.40), it stands somewhere on those bearings nearer
  // the camera: with near_cone, the stamp covers the cone to the robot, as far in as keep_clear_m
  // (0.35 m).
  const WorldGrid grid = seenFree();
  const auto stamped = [&](const MovingTracker& tracker, double x, double y) {
    TerrainMap window;
    window.reset(kGrid);
    tracker.stampInto(1.0, kRobot, 0.35, window);
    return window.cls[*kGrid.cellAt(x, y)];
  };
  MovingTrackerOptions cone = on();
  cone.near_cone = true;
  MovingTracker tracker(cone);
  tracker.update(1.0, twoCells(ObstacleCause::kNear), kRobot, grid);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_TRUE(tracker.tracks()[0].last_seen_near);
  MovingTracker plain(on());  // off by default: its disc alone
  plain.update(1.0, twoCells(ObstacleCause::kNear), kRobot, grid);
  EXPECT_EQ(stamped(plain, 0.85, 0.40), CellClass::kObstacle);
  EXPECT_EQ(stamped(plain, 0.45, 0.25), CellClass::kUnknown);
  EXPECT_EQ(stamped(tracker, 0.85, 0.40), CellClass::kObstacle);
  EXPECT_EQ(stamped(tracker, 0.45, 0.25), CellClass::kObstacle);   // on its bearing, 0.43 m nearer
  EXPECT_EQ(stamped(tracker, 0.45, -0.35), CellClass::kUnknown);   // off it
  EXPECT_EQ(stamped(tracker, 0.15, 0.05), CellClass::kUnknown);    // the body's own place
  EXPECT_EQ(stamped(tracker, 1.45, 0.65), CellClass::kUnknown);    // not beyond where it is tracked
  // Seen again there, in range (standing cells with points): only its disc is stamped.
  tracker.update(1.0, frame(Eigen::Vector2d(0.85, 0.40)), kRobot, grid);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_FALSE(tracker.tracks()[0].last_seen_near);
  EXPECT_EQ(stamped(tracker, 0.85, 0.40), CellClass::kObstacle);
  EXPECT_EQ(stamped(tracker, 0.45, 0.25), CellClass::kUnknown);
}

TEST(MovingTracker, ABlobOfHolesInTheDisparityHasNoHeight) {
  // A box's shadow: floor hidden behind holes (kHidden), no point seen standing; one cell of points
  // 0.4 m high gives the blob that height.
  const WorldGrid grid = seenFree();
  TerrainMap m = frame(Eigen::Vector2d(1.5, 0.0));
  for (int cell = 0; cell < kGrid.size(); ++cell)
    if (m.cause[cell] == ObstacleCause::kObstacle) m.cause[cell] = ObstacleCause::kHidden;
  MovingTracker tracker(on());
  const std::vector<MovingBlob> holes = tracker.update(1.0, m, kRobot, grid);
  ASSERT_EQ(holes.size(), 1u);
  EXPECT_EQ(holes[0].top_m, 0.0f);
  EXPECT_FALSE(seenStanding(holes[0], 0.1, 2));  // the watch's test (MissionOptions::watch_min_top_m)
  EXPECT_TRUE(seenStanding(holes[0], 0.0, 0));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_FALSE(seenStanding(tracker.tracks()[0], 0.1, 2));  // its track, not for the back-ups
  const int one = *kGrid.cellAt(1.5, 0.0);
  m.cause[one] = ObstacleCause::kObstacle;
  m.top_m[one] = 0.4f;
  const std::vector<MovingBlob> standing = tracker.update(1.0, m, kRobot, grid);
  ASSERT_EQ(standing.size(), 1u);
  EXPECT_FLOAT_EQ(standing[0].top_m, 0.4f);
  EXPECT_TRUE(seenStanding(standing[0], 0.1, 2));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_TRUE(seenStanding(tracker.tracks()[0], 0.1, 2));  // once seen standing, it stays so
  // Two cells of something too near to match count without a point seen.
  MovingBlob near;
  near.cells = near.near_cells = 2;
  EXPECT_TRUE(seenStanding(near, 0.1, 2));
  EXPECT_FALSE(seenStanding(near, 0.1, 0));
}

TEST(MovingTracker, FollowsTheVelocityOfWhatWalksTowardsTheRobot) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(on());
  tracker.update(1.0, frame(Eigen::Vector2d(2.6, 0.5)), kRobot, grid);
  tracker.update(1.5, frame(Eigen::Vector2d(2.0, 0.5)), kRobot, grid);
  tracker.update(2.0, frame(Eigen::Vector2d(1.5, 0.5)), kRobot, grid);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const MovingTrack& t = tracker.tracks()[0];
  EXPECT_EQ(t.sightings, 3);
  EXPECT_NEAR(t.velocity_mps.x(), -1.1, 0.05);  // the mean of -1.2 and -1.0 m/s
  EXPECT_NEAR(t.velocity_mps.y(), 0.0, 0.05);
  EXPECT_NEAR(t.position_m.x(), 1.5, 0.06);
  EXPECT_NEAR(t.predicted(0.5, 0.6).x(), 0.95, 0.1);
  EXPECT_EQ(t.predicted(5.0, 0.6), t.predicted(0.6, 0.6));  // followed at most horizon_s
}

TEST(MovingTracker, ATrackGoneIntoTheBlindZoneIsKeptAndStampedUntilForgotten) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(recalling(60.0));
  tracker.update(1.0, frame(Eigen::Vector2d(1.6, 0.3)), kRobot, grid);
  tracker.update(1.5, frame(Eigen::Vector2d(1.1, 0.3)), kRobot, grid);
  // The next frames see the floor only from 1.6 m on: the person is nearer, unseen.
  tracker.update(2.5, frame(std::nullopt, 1.6), kRobot, grid);
  tracker.update(4.0, frame(std::nullopt, 1.6), kRobot, grid);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  // Stamped from where it was last seen (1.1 m) to 0.6 s of its 1 m/s on (0.5 m), outside 0.35 m.
  TerrainMap window;
  window.reset(kGrid);
  tracker.stampInto(4.0, kRobot, 0.35, window);
  const auto cls = [&](double x, double y) { return window.cls[*kGrid.cellAt(x, y)]; };
  EXPECT_EQ(cls(1.15, 0.35), CellClass::kObstacle);
  EXPECT_EQ(cls(0.55, 0.35), CellClass::kObstacle);
  EXPECT_EQ(cls(0.15, 0.05), CellClass::kUnknown);  // the body's own place
  EXPECT_EQ(cls(2.05, 0.35), CellClass::kUnknown);
  EXPECT_EQ(cls(1.15, -0.45), CellClass::kUnknown);
  tracker.update(6.6, frame(std::nullopt, 1.6), kRobot, grid);
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_TRUE(tracker.lost().empty());  // it walked at 1 m/s: not recalled where it was last seen
}

TEST(MovingTracker, ATrackOutOfSightFartherOffIsForgottenSooner) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(quickToForget());
  tracker.update(1.0, frame(Eigen::Vector2d(2.6, 1.1)), kRobot, grid);
  tracker.update(2.5, frame(std::nullopt, 2.95), kRobot, grid);  // it is not seen, nor its place
  EXPECT_EQ(tracker.tracks().size(), 1u);
  tracker.update(3.5, frame(std::nullopt, 2.95), kRobot, grid);
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(MovingTracker, ASlopeOrATableTopAppearingIsNotSomethingWalking) {
  const WorldGrid grid = seenFree();
  for (const ObstacleCause cause : {ObstacleCause::kSlope, ObstacleCause::kStep, ObstacleCause::kOverhang}) {
    TerrainMap m = frame(Eigen::Vector2d(1.2, 0.2));
    for (int cell = 0; cell < kGrid.size(); ++cell)
      if (m.cls[cell] == CellClass::kObstacle) m.cause[cell] = cause;
    MovingTracker tracker(on());
    EXPECT_TRUE(tracker.update(1.0, m, kRobot, grid).empty()) << toString(cause);
  }
}

/// `m` with obstacle cells of something standing (1.7 m top) at the centres in [lo, hi].
void addStanding(TerrainMap& m, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  for (int cell = 0; cell < kGrid.size(); ++cell) {
    const Eigen::Vector2d c = kGrid.centre(cell);
    if ((c.array() < lo.array()).any() || (c.array() > hi.array()).any()) continue;
    m.cls[cell] = CellClass::kObstacle;
    m.cause[cell] = ObstacleCause::kObstacle;
    m.top_m[cell] = 1.7f;
  }
}

TEST(MovingTracker, AKnownWallsEndSeenALittleOffIsNotSomethingWalking) {
  // A wall along x = 2.05 m, y in [-0.5, 0.5], known to the grid, with the floor before it seen
  // free. A frame sees the wall's end 10 cm nearer than it is: four cells on that floor, but
  // joined to the ten of the wall the grid knows.
  WorldGrid grid = seenFree();
  TerrainMap wall = frame(std::nullopt);
  addStanding(wall, {2.0, -0.5}, {2.1, 0.5});
  for (int k = 0; k < 4; ++k) grid.integrate(wall, kRobot, kCamera);
  TerrainMap off = wall;
  addStanding(off, {1.9, 0.1}, {2.0, 0.5});
  MovingTracker tracker(on());
  EXPECT_TRUE(tracker.update(1.0, off, kRobot, grid).empty());
  // Without the rule the end starts a track; and a person alone on that floor still does.
  MovingTrackerOptions every = on();
  every.max_known_share = 1.0;
  MovingTracker without(every);
  EXPECT_EQ(without.update(1.0, off, kRobot, grid).size(), 1u);
  TerrainMap person = wall;
  addStanding(person, {1.2, -0.1}, {1.4, 0.1});
  EXPECT_EQ(tracker.update(1.5, person, kRobot, grid).size(), 1u);
}

TEST(MovingTracker, ATrackWhosePlaceIsSeenFreeEnds) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(on());
  tracker.update(1.0, frame(Eigen::Vector2d(2.0, -0.5)), kRobot, grid);
  tracker.update(1.5, frame(std::nullopt), kRobot, grid);
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(MovingTracker, AStandingTrackForgottenOutOfSightIsRecalledUntilItsPlaceIsSeenFree) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(recalling(20.0));
  // Something stands at 0.8 m (twice seen in the same place), then the floor is seen from 1.6 m on only.
  tracker.update(1.0, frame(Eigen::Vector2d(0.8, 0.3)), kRobot, grid);
  tracker.update(1.5, frame(Eigen::Vector2d(0.8, 0.3)), kRobot, grid);
  tracker.update(7.0, frame(std::nullopt, 1.6), kRobot, grid);
  EXPECT_TRUE(tracker.tracks().empty());  // forgotten: no longer planned on ...
  ASSERT_EQ(tracker.lost().size(), 1u);   // ... but recalled where it stood
  EXPECT_NEAR(tracker.lost()[0].position_m.x(), 0.8, 0.06);
  tracker.update(15.0, frame(std::nullopt, 1.6), kRobot, grid);
  EXPECT_EQ(tracker.lost().size(), 1u);
  tracker.update(16.0, frame(std::nullopt), kRobot, grid);  // its place seen free: gone
  EXPECT_TRUE(tracker.lost().empty());
  // Not seen again or seen free, it is dropped recall_s after its last sighting.
  MovingTracker aged(recalling(20.0));
  aged.update(1.0, frame(Eigen::Vector2d(0.8, 0.3)), kRobot, grid);
  aged.update(7.0, frame(std::nullopt, 1.6), kRobot, grid);
  EXPECT_EQ(aged.lost().size(), 1u);
  aged.update(21.5, frame(std::nullopt, 1.6), kRobot, grid);
  EXPECT_TRUE(aged.lost().empty());
}

TEST(MovingTracker, TwoThingsAreTwoTracks) {
  const WorldGrid grid = seenFree();
  MovingTracker tracker(on());
  TerrainMap m = frame(Eigen::Vector2d(1.5, 1.0));
  const TerrainMap b = frame(Eigen::Vector2d(1.5, -1.0));
  for (int cell = 0; cell < kGrid.size(); ++cell)
    if (b.cls[cell] == CellClass::kObstacle) m.cls[cell] = CellClass::kObstacle, m.cause[cell] = b.cause[cell];
  EXPECT_EQ(tracker.update(1.0, m, kRobot, grid).size(), 2u);
  EXPECT_EQ(tracker.tracks().size(), 2u);
  EXPECT_EQ(tracker.tracksStarted(), 2);
}

TEST(MovingTracker, TurnedOffItTracksNothing) {
  const WorldGrid grid = seenFree();
  MovingTrackerOptions off;
  off.enabled = false;
  MovingTracker tracker(off);
  EXPECT_TRUE(tracker.update(1.0, frame(Eigen::Vector2d(1.5, 0.0)), kRobot, grid).empty());
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(MovingTracker, RejectsOptionsOutOfRange) {
  MovingTrackerOptions o;
  o.gate_m = 0;
  EXPECT_THROW(MovingTracker{o}, Error);
  o = {};
  o.cleared_share = 1.5;
  EXPECT_THROW(MovingTracker{o}, Error);
  o = {};
  o.max_known_share = 0;
  EXPECT_THROW(MovingTracker{o}, Error);
  o = {};
  o.min_near_cells = -1;
  EXPECT_THROW(MovingTracker{o}, Error);
  o = {};
  o.recall_s = -1;
  EXPECT_THROW(MovingTracker{o}, Error);
}

}  // namespace
}  // namespace stereonav::mapping
