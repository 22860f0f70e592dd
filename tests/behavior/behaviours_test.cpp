// §V: each behaviour layer alone, and the arbitration between them.
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include "stereonav/behavior/behaviours.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::behavior {
namespace {

const mapping::GridGeometry kGrid = mapping::WindowOptions{}.geometry();

Situation at(double x, double y, double yaw, Eigen::Vector2d goal) {
  Situation s;
  s.pose = Pose3{x, y, 0.05, yaw, 0, 0};
  s.goal_m = goal;
  return s;
}

/// The robot at the origin facing +x with a plan on `map` towards `goal`.
Situation planned(const planning::Plan& plan, const planning::ArcPlanner& planner, const mapping::TerrainMap& map,
                  Eigen::Vector2d goal) {
  Situation s = at(0, 0, 0, goal);
  s.plan = &plan;
  s.planner = &planner;
  s.map = &map;
  return s;
}

TEST(Survive, SilentWhenAllIsWell) { EXPECT_FALSE(Survive().propose(at(0, 0, 0, {5, 0}))); }

TEST(Survive, StopsOnCollisionFaultEmergencyAndTimeLimit) {
  const Survive survive(SurviveOptions{0.5, 100.0, 2});
  auto check = [&](Situation s, MissionStatus expected) {
    const auto p = survive.propose(s);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->ends, expected);
    EXPECT_EQ(p->command.v_mps, 0.0);
    EXPECT_EQ(p->command.omega_radps, 0.0);
  };
  // One fault at a time, each on an otherwise healthy situation.
  const std::pair<void (*)(Situation&), MissionStatus> faults[] = {
      {[](Situation& s) { s.bumper = true, s.bumper_cycles = 2; }, MissionStatus::kCollision},
      // A first cycle's press stops the robot but ends nothing: it may be the bumper's chatter.
      {[](Situation& s) { s.bumper = true, s.bumper_cycles = 1; }, MissionStatus::kRunning},
      {[](Situation& s) { s.emergency_stop = true; }, MissionStatus::kEmergencyStop},
      {[](Situation& s) { s.seconds_since_encoders = 0.8; }, MissionStatus::kSensorFault},
      {[](Situation& s) { s.pose_valid = false; }, MissionStatus::kSensorFault},
      {[](Situation& s) { s.time_s = 101; }, MissionStatus::kTimeout},
      // A blind camera stops the robot until it sees again; blind too long, the mission ends.
      {[](Situation& s) { s.camera_blind = true, s.seconds_camera_blind = 5; }, MissionStatus::kRunning},
      {[](Situation& s) { s.camera_blind = true, s.seconds_camera_blind = 31; }, MissionStatus::kSensorFault},
      // A stalled wheel stops the robot for a new try; stalled again and again, the mission ends.
      {[](Situation& s) { s.wheel_stalled = true; }, MissionStatus::kRunning},
      {[](Situation& s) { s.wheel_given_up = true; }, MissionStatus::kSensorFault},
  };
  for (const auto& [inject, expected] : faults) {
    Situation s = at(0, 0, 0, {5, 0});
    inject(s);
    check(s, expected);
  }
  // Blind for less than the grace (a pair or two washed out): the plan goes on.
  Situation glimpse = at(0, 0, 0, {5, 0});
  glimpse.camera_blind = true, glimpse.seconds_camera_blind = 0.2;
  EXPECT_FALSE(survive.propose(glimpse));
}

TEST(GoalSeek, SteersTowardsTheGoalAndTurnsOnTheSpotWhenItIsBehind) {
  const GoalSeek seek;
  const auto left = seek.propose(at(0, 0, 0, {2, 1}));
  ASSERT_TRUE(left);
  EXPECT_GT(left->command.omega_radps, 0);
  EXPECT_GT(left->command.v_mps, 0);
  const auto behind = seek.propose(at(0, 0, 0, {-2, -0.1}));
  ASSERT_TRUE(behind);
  EXPECT_EQ(behind->command.v_mps, 0.0);
  EXPECT_LT(behind->command.omega_radps, 0);  // the shorter way round
  const auto near = seek.propose(at(0, 0, 0, {0.3, 0}));
  EXPECT_LT(near->command.v_mps, left->command.v_mps);  // slows down near the goal
}

TEST(GoalSeek, StopsInsideTheThresholdOnceNoLongerClosingIn) {
  GoalSeek seek(GoalOptions{.threshold_m = 0.2, .arrival_m = 0.03});
  EXPECT_FALSE(seek.reached(at(0, 0, 0, {0.5, 0})));
  EXPECT_FALSE(seek.reached(at(0.35, 0, 0, {0.5, 0})));  // inside, still closing in: drive on
  EXPECT_FALSE(seek.reached(at(0.42, 0, 0, {0.5, 0})));
  const auto r = seek.reached(at(0.42, 0.0, 0, {0.5, 0}));  // no longer closer
  ASSERT_TRUE(r);
  EXPECT_EQ(r->ends, MissionStatus::kReached);
  GoalSeek fresh;
  EXPECT_TRUE(fresh.reached(at(0.49, 0, 0, {0.5, 0})));  // within the arrival distance at once
}

planning::Plan planOn(const planning::ArcPlanner& planner, const mapping::TerrainMap& map, const Eigen::Vector2d& goal) {
  return planner.plan(map, goal);
}

/// A window whose every cell is of one class.
mapping::TerrainMap mapOf(mapping::CellClass c) {
  mapping::TerrainMap map;
  map.reset(kGrid);
  std::fill(map.cls.begin(), map.cls.end(), c);
  return map;
}

TEST(Avoid, FollowsTheChosenArcAndStaysSilentWhenTheWayIsClear) {
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kPassable);
  const planning::Plan plan = planOn(planner, map, {1.0, 1.2});
  Avoid avoid;
  Situation s = planned(plan, planner, map, {1.0, 1.2});
  avoid.onNewPlan(s);
  const auto p = avoid.propose(s);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->command.omega_radps, planner.arcs()[plan.chosen].omega_radps, 1e-12);
  EXPECT_NEAR(p->command.v_mps, plan.v_mps, 1e-12);
  s.direct_path_clear = true;
  EXPECT_FALSE(avoid.propose(s));
  EXPECT_TRUE(directPathClear(map, {1.0, 1.2}, 0.45));
  map.cls[*kGrid.cellAt(0.5, 0.6)] = mapping::CellClass::kObstacle;
  EXPECT_FALSE(directPathClear(map, {1.0, 1.2}, 0.45));
  EXPECT_FALSE(directPathClear(map, {10.0, 0.0}, 0.45));  // off the map: not known to be clear
}

TEST(Avoid, RecoversWhenNoArcIsFeasibleAndGivesUpAfterAll) {
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kBlocked);
  const planning::Plan plan = planOn(planner, map, {2.0, 0.5});
  ASSERT_EQ(plan.status, planning::PlanStatus::kNoFeasibleArc);
  AvoidOptions o;
  o.max_recoveries = 4;
  Avoid avoid(o);
  Situation s = at(0, 0, 0, {2.0, 0.5});
  s.plan = &plan;
  s.planner = &planner;
  avoid.onNewPlan(s);
  const auto turn = avoid.propose(s);
  ASSERT_TRUE(turn);
  EXPECT_GT(turn->command.omega_radps, 0);  // towards the goal's side (left)
  EXPECT_EQ(turn->ends, MissionStatus::kRunning);
  EXPECT_TRUE(avoid.recovering());
  for (int k = 0; k < 4; ++k) avoid.onNewPlan(s);
  const auto done = avoid.propose(s);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->ends, MissionStatus::kUnreachable);
}

TEST(Avoid, RecoveryStepsBlockedOnlyByWhatMovesCanBeLeftOutOfTheCountTowardsGivingUp) {
  // People pacing about the robot after its giving way ran out: without the count of steps blocked
  // by what moves, it goes on turning and looking, and gives up only after max_recoveries steps
  // blocked by what stands.
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kBlocked);
  const planning::Plan plan = planOn(planner, map, {2.0, 0.5});
  AvoidOptions o;
  o.max_recoveries = 4;
  o.count_steps_blocked_by_moving = false;
  Avoid avoid(o);
  Situation s = planned(plan, planner, map, {2.0, 0.5});
  s.blocked_by_moving = true;
  avoid.onNewPlan(s);  // gives way first
  EXPECT_TRUE(avoid.yielding());
  s.time_s = o.max_yield_s + 1;
  for (int k = 0; k < 10; ++k) avoid.onNewPlan(s);
  EXPECT_TRUE(avoid.recovering());
  EXPECT_EQ(avoid.recoveries(), 10);
  EXPECT_EQ(avoid.propose(s)->ends, MissionStatus::kRunning);
  s.blocked_by_moving = false;
  for (int k = 0; k < 4; ++k) avoid.onNewPlan(s);
  EXPECT_EQ(avoid.propose(s)->ends, MissionStatus::kRunning);
  avoid.onNewPlan(s);
  EXPECT_EQ(avoid.propose(s)->ends, MissionStatus::kUnreachable);
  // Counted (the default): the fifth step blocked by what moves gives up.
  o.count_steps_blocked_by_moving = true;
  Avoid counting(o);
  s.blocked_by_moving = true;
  s.time_s = 0;
  counting.onNewPlan(s);
  s.time_s = o.max_yield_s + 1;
  for (int k = 0; k < 5; ++k) counting.onNewPlan(s);
  EXPECT_EQ(counting.propose(s)->ends, MissionStatus::kUnreachable);
}

TEST(Avoid, APlanBlockedOnlyByWhatMovesGivesWayAndWaitsInsteadOfRecovering) {
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kBlocked);  // what the tracker keeps, grown by the body
  for (int cell = 0; cell < kGrid.size(); ++cell)
    if (kGrid.centre(cell).x() < 0) map.cls[cell] = mapping::CellClass::kPassable;  // the floor behind is free
  const planning::Plan plan = planOn(planner, map, {2.0, 0.5});
  ASSERT_EQ(plan.status, planning::PlanStatus::kNoFeasibleArc);
  AvoidOptions o;
  o.max_yield_s = 5.0;
  Avoid avoid(o);
  Situation s = planned(plan, planner, map, {2.0, 0.5});
  s.blocked_by_moving = true;
  avoid.onNewPlan(s);
  const auto back = avoid.propose(s);
  ASSERT_TRUE(back);
  EXPECT_LT(back->command.v_mps, 0);  // first room for a person who stopped for the robot
  EXPECT_EQ(back->command.omega_radps, 0.0);
  EXPECT_FALSE(avoid.recovering());
  s.distance_m = o.yield_backup_m;
  const auto wait = avoid.propose(s);
  ASSERT_TRUE(wait);
  EXPECT_EQ(wait->command.v_mps, 0.0);
  EXPECT_EQ(wait->command.omega_radps, 0.0);  // standing, not turning about
  EXPECT_EQ(wait->ends, MissionStatus::kRunning);
  for (double t = 1; t < 5; t += 1) {
    s.time_s = t;
    avoid.onNewPlan(s);
  }
  EXPECT_TRUE(avoid.yielding());
  EXPECT_EQ(avoid.recoveries(), 0);
  // Still blocked after max_yield_s: recover as usual.
  s.time_s = 5.5;
  avoid.onNewPlan(s);
  EXPECT_FALSE(avoid.yielding());
  EXPECT_TRUE(avoid.recovering());
  EXPECT_NE(avoid.propose(s)->command.omega_radps, 0.0);
  AvoidOptions bad = o;
  bad.yield_backup_m = -0.1;
  EXPECT_THROW(Avoid{bad}, Error);
  bad = o;
  bad.max_yield_s = -1;
  EXPECT_THROW(Avoid{bad}, Error);
  // Blocked by what stands (not by what moves): a recovery at once.
  Avoid plain(o);
  s.blocked_by_moving = false;
  plain.onNewPlan(s);
  EXPECT_TRUE(plain.recovering());
}

TEST(Avoid, GivingWayWithTheCheckDoesNotBackUpIntoSomethingTrackedBehind) {
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kBlocked);
  for (int cell = 0; cell < kGrid.size(); ++cell)
    if (kGrid.centre(cell).x() < 0) map.cls[cell] = mapping::CellClass::kPassable;  // seen free, before
  const planning::Plan plan = planOn(planner, map, {2.0, 0.5});
  AvoidOptions checks;
  checks.backup_checks_tracks = true;
  const auto first_move = [&](std::vector<TrackedDisc> tracks, const AvoidOptions& o) {
    Avoid avoid(o);
    Situation s = planned(plan, planner, map, {2.0, 0.5});
    s.blocked_by_moving = true;
    s.tracks = std::move(tracks);
    avoid.onNewPlan(s);
    return avoid.propose(s)->command.v_mps;
  };
  EXPECT_LT(first_move({}, checks), 0);
  EXPECT_LT(first_move({{{0.6, 0.0}, 0.35}}, checks), 0);   // the one given way to, ahead
  EXPECT_LT(first_move({{{-1.6, 0.0}, 0.35}}, checks), 0);  // behind, but well beyond the back-up and the margin
  // Behind, within the margin of the strip the body backs into (a person who stopped for the robot
  // is placed up to half a metre too far): it stands, and waits ...
  EXPECT_EQ(first_move({{{-0.5, -0.7}, 0.35}}, checks), 0.0);
  EXPECT_EQ(first_move({{{-0.3, 0.0}, 0.35}}, checks), 0.0);
  EXPECT_LT(first_move({{{-0.3, 0.0}, 0.35}}, AvoidOptions{}), 0);  // ... with the check; without (the default) it backs up
  AvoidOptions bad;
  bad.backup_track_margin_m = -0.1;
  EXPECT_THROW(Avoid{bad}, Error);
}

// A mission maps in its calibration turn without giving the plan to the avoid layer; with the
// camera then blind the next plan comes late. Such a plan without a feasible arc (chosen -1) once
// indexed arcs()[-1] and drove on whatever memory lay before the arcs (the fault matrix's
// camera_overexposed missions differed with the thread they ran on).
TEST(Avoid, APlanWithoutAFeasibleArcThatItWasNotGivenDrivesNothing) {
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kBlocked);
  const planning::Plan plan = planOn(planner, map, {2.0, 0.5});
  ASSERT_EQ(plan.chosen, -1);
  Avoid avoid;
  const auto p = avoid.propose(planned(plan, planner, map, {2.0, 0.5}));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->command.v_mps, 0.0);
  EXPECT_EQ(p->command.omega_radps, 0.0);
  EXPECT_EQ(p->ends, MissionStatus::kRunning);
}

/// A cramped place: no feasible arc, every cell within masks (Blocked), the ground seen free or not,
/// one obstacle cell ahead; the avoid layer's first recovery command there.
class CrampedAvoid : public ::testing::Test {
 protected:
  std::optional<Proposal> start(double obstacle_x, bool ground_seen, std::vector<TrackedDisc> tracks = {}) {
    map_.reset(kGrid);
    std::fill(map_.cls.begin(), map_.cls.end(), mapping::CellClass::kBlocked);
    if (ground_seen) std::fill(map_.ground_m.begin(), map_.ground_m.end(), 0.0f);
    map_.cls[*kGrid.cellAt(obstacle_x, 0.1)] = mapping::CellClass::kObstacle;
    plan_ = planOn(planner_, map_, {2.0, 0.5});
    EXPECT_EQ(plan_.status, planning::PlanStatus::kNoFeasibleArc);
    AvoidOptions o;
    o.backup_checks_tracks = !tracks.empty();
    avoid_ = Avoid(o);
    s_ = planned(plan_, planner_, map_, {2.0, 0.5});
    s_.tracks = std::move(tracks);
    avoid_.onNewPlan(s_);
    return avoid_.propose(s_);
  }
  const planning::ArcPlanner planner_{kGrid};
  mapping::TerrainMap map_;
  planning::Plan plan_;
  Avoid avoid_;
  Situation s_;
};

TEST_F(CrampedAvoid, BacksUpBeforeTurningInPlaceWhenTheBodysCornersWouldSweepAnObstacle) {
  for (const double obstacle_x : {0.2, 0.5}) {
    const auto first = start(obstacle_x, true);
    ASSERT_TRUE(first);
    if (obstacle_x < AvoidOptions{}.turn_sweep_radius_m) {
      // 0.22 m from the axis: inside the 0.21 m a corner sweeps, and half a cell. Back up first ...
      EXPECT_LT(first->command.v_mps, 0) << first->reason;
      EXPECT_EQ(first->command.omega_radps, 0);
      s_.distance_m = 0.2;  // ... as far as the map reaches behind the body, then turn.
      const auto then = avoid_.propose(s_);
      ASSERT_TRUE(then);
      EXPECT_EQ(then->command.v_mps, 0);
      EXPECT_GT(then->command.omega_radps, 0);
    } else {
      EXPECT_EQ(first->command.v_mps, 0);  // clear of the sweep: turn at once
      EXPECT_GT(first->command.omega_radps, 0);
    }
  }
}

TEST_F(CrampedAvoid, BacksUpAwayFromWhatItsCornersWouldSweepEvenWithSomethingTrackedBehind) {
  // Turning in place there would hit what stands ahead; the track behind is where it was last seen.
  const auto first = start(0.2, true, {{{-0.5, -0.3}, 0.35}});
  ASSERT_TRUE(first);
  EXPECT_LT(first->command.v_mps, 0) << first->reason;
}

TEST_F(CrampedAvoid, DoesNotBackUpIntoCellsTheMaskCoversButNobodySaw) {
  // The same cramped place, but the ground behind was never seen (Unknown under the mask): a low
  // table top's edge may be there. No back-up.
  const auto first = start(0.2, false);
  ASSERT_TRUE(first);
  EXPECT_GE(first->command.v_mps, 0) << first->reason;
}

TEST(Avoid, NoProgressForTooLongIsUnreachable) {
  AvoidOptions o;
  o.no_progress_s = 10;
  Avoid avoid(o);
  Situation s = at(0, 0, 0, {5, 0});
  s.direct_path_clear = true;
  EXPECT_FALSE(avoid.propose(s));
  s.time_s = 11;
  const auto p = avoid.propose(s);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->ends, MissionStatus::kUnreachable);
}

TEST(Avoid, WithARouteProgressIsAlongItAndARouteBlockedForTooLongIsUnreachable) {
  AvoidOptions o;
  o.no_progress_s = 10;
  Avoid avoid(o);
  Situation s = at(0, 0, 0, {5, 0});
  s.direct_path_clear = true;
  s.route_cost_m = 5.0;
  EXPECT_FALSE(avoid.propose(s));
  // Driving away from the goal along the route (out of a pen) is progress: the route shortens.
  for (int k = 1; k <= 4; ++k) {
    s.time_s = 8.0 * k;
    s.pose.x_m = -0.5 * k;
    s.route_cost_m = 5.0 - 0.5 * k;
    EXPECT_FALSE(avoid.propose(s)) << k;
  }
  // The map shows the way blocked and the route grows by 4 m: the clock starts afresh ...
  s.time_s = 40, s.route_cost_m = 7.0;
  EXPECT_FALSE(avoid.propose(s));
  s.time_s = 49;
  EXPECT_FALSE(avoid.propose(s));
  // ... and without progress along the new route it runs out.
  s.time_s = 51;
  auto p = avoid.propose(s);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->ends, MissionStatus::kUnreachable);
  // Every route blocked by seen obstacles: unreachable once it has lasted blocked_route_s.
  Avoid fresh(o);
  Situation b = at(0, 0, 0, {5, 0});
  b.direct_path_clear = true;
  b.route_cost_m = std::numeric_limits<double>::infinity();
  b.seconds_route_blocked = 0.5 * o.blocked_route_s;
  EXPECT_FALSE(fresh.propose(b));
  b.seconds_route_blocked = 1.5 * o.blocked_route_s;
  p = fresh.propose(b);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->ends, MissionStatus::kUnreachable);
  EXPECT_NE(p->reason.find("blocked"), std::string::npos);
}

TEST(Avoid, ARouteBlockedWhilePeopleAreAboutIsWaitedOnLonger) {
  // Something standing seen move 5 s ago: a person may stand in the way, so the route blocked
  // ends the mission only after blocked_route_people_s; 40 s after the last, after blocked_route_s.
  const AvoidOptions o;
  ASSERT_GT(o.blocked_route_people_s, 1.5 * o.blocked_route_s);
  const auto ends = [&](double seconds_blocked, double seconds_since_people) {
    Avoid avoid(o);
    Situation s = at(0, 0, 0, {5, 0});
    s.direct_path_clear = true;
    s.route_cost_m = std::numeric_limits<double>::infinity();
    s.seconds_route_blocked = seconds_blocked;
    s.seconds_since_people = seconds_since_people;
    const auto p = avoid.propose(s);
    return p && p->ends == MissionStatus::kUnreachable;
  };
  EXPECT_FALSE(ends(1.5 * o.blocked_route_s, 5.0));
  EXPECT_TRUE(ends(1.1 * o.blocked_route_people_s, 5.0));
  EXPECT_TRUE(ends(1.5 * o.blocked_route_s, o.people_about_s + 10.0));
  AvoidOptions bad;
  bad.blocked_route_people_s = 0.5 * bad.blocked_route_s;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(Avoid, ARecoveryTurnsTowardsTheRouteRatherThanTheGoal) {
  const planning::ArcPlanner planner(kGrid);
  mapping::TerrainMap map = mapOf(mapping::CellClass::kBlocked);
  const planning::Plan plan = planOn(planner, map, {2.0, 0.5});
  Avoid avoid;
  Situation s = planned(plan, planner, map, {2.0, 0.5});  // the goal to the left
  s.route_ahead_m = Eigen::Vector2d(-0.5, -1.0);          // the route out to the right
  avoid.onNewPlan(s);
  const auto turn = avoid.propose(s);
  ASSERT_TRUE(turn);
  EXPECT_LT(turn->command.omega_radps, 0);
}

TEST(Arbiter, SurviveOverridesEverythingAndAvoidOverridesGoalSeeking) {
  Arbiter arbiter;
  Proposal survive{MotorCommand{}, "stop", MissionStatus::kCollision};
  Proposal avoid{MotorCommand{0.3, 0.2, 0, 0}, "arc", MissionStatus::kRunning};
  Proposal goal{MotorCommand{0.3, -0.5, 0, 0}, "goal", MissionStatus::kRunning};
  std::string winner;
  Proposal p = arbiter.arbitrate({{"survive", survive}, {"avoid", avoid}, {"goal", goal}}, 1.0, &winner);
  EXPECT_EQ(winner, "survive");
  EXPECT_EQ(p.ends, MissionStatus::kCollision);
  EXPECT_EQ(p.command.v_mps, 0.0);
  p = arbiter.arbitrate({{"survive", std::nullopt}, {"avoid", avoid}, {"goal", goal}}, 1.0, &winner);
  EXPECT_EQ(winner, "avoid");
  EXPECT_NEAR(p.command.omega_radps, 0.2, 1e-12);
  p = arbiter.arbitrate({{"survive", std::nullopt}, {"avoid", std::nullopt}, {"goal", goal}}, 1.0, &winner);
  EXPECT_EQ(winner, "goal");
  p = arbiter.arbitrate({{"survive", std::nullopt}, {"avoid", std::nullopt}, {"goal", std::nullopt}}, 1.0, &winner);
  EXPECT_EQ(winner, "none");
  EXPECT_EQ(p.command.v_mps, 0.0);
}

TEST(Arbiter, LimitsAcceleration) {
  Arbiter arbiter(ArbiterOptions{0.5, 3.0});
  const Proposal go{MotorCommand{0.3, 1.0, 0, 0}, "go", MissionStatus::kRunning};
  Proposal p = arbiter.arbitrate({{"avoid", go}}, 0.1);
  EXPECT_NEAR(p.command.v_mps, 0.05, 1e-12);  // 0.5 m/s^2 over 0.1 s
  EXPECT_NEAR(p.command.omega_radps, 0.3, 1e-12);
  p = arbiter.arbitrate({{"avoid", go}}, 0.1);
  EXPECT_NEAR(p.command.v_mps, 0.10, 1e-12);
  EXPECT_THROW(Arbiter(ArbiterOptions{-1, 3}), Error);
}

}  // namespace
}  // namespace stereonav::behavior
