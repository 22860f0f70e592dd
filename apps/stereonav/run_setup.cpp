#include "run_setup.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "stereonav/config/robot_config.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/mission/sim_view.hpp"

namespace stereonav::app {
namespace {

std::pair<int, int> parsePixel(const std::string& text) {
  int u = 0, v = 0;
  char c = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &u, &c, &v, &extra) != 3 || c != ',') {
    throw Error(fmt::format("--goal-pixel '{}': write u,v in pixels of the left image, e.g. 320,300", text));
  }
  return {u, v};
}

std::string fileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// --robot serial[:PATH[@BAUD]], --camera and --calib over the robot config's `robot` section.
RobotDevices robotDevices(const RunArgs& a, const config::RobotHardware& hw) {
  RobotDevices d;
  if (a.robot == "serial") {
    if (hw.port.empty()) {
      throw Error("--robot serial: give the port (serial:/dev/ttyUSB0[@115200]) or set robot.port in the --config file");
    }
    d.port = robot::SerialSpec{hw.port, hw.baud};
  } else {
    d.port = robot::parseSerialSpec(a.robot);
  }
  d.camera = a.camera.empty() ? hw.camera : a.camera;
  d.calib = a.calib.empty() ? hw.calib : a.calib;
  if (d.camera.empty()) {
    throw Error(fmt::format("--robot {}: give its stereo source with --camera (docs/cameras.md) or robot.camera in the "
                            "--config file",
                            a.robot));
  }
  return d;
}

}  // namespace

RunSetup prepareRun(const RunArgs& a) {
  RunSetup s{a.world_yaml.empty() ? sim::loadWorld(a.world) : sim::parseWorld(a.world_yaml, a.world), {}, {}, {}};
  behavior::MissionOptions& o = s.options;
  o = mission::defaultMissionOptions();
  o.goal.threshold_m = a.goal_threshold_m;
  o.goal.arrival_m = std::min(o.goal.arrival_m, a.goal_threshold_m);
  o.survive.time_limit_s = a.time_limit_s;
  o.declination_rad = s.world.magnetic_declination_rad;
  o.perception.matcher.kind = mission::parseMatcherKind(a.matcher);
  mission::applyPlannerName(o, a.planner);
  const config::RobotConfig config =
      a.config_yaml.empty()
          ? mission::applyRobotConfig(o, a.config, a.estimator, a.complex)
          : mission::applyRobotConfigText(o, a.config_yaml, fmt::format("{} (as recorded)", a.config), a.estimator,
                                          a.complex);
  if (!a.goal.empty() && !a.goal_pixel.empty()) throw Error("give --goal or --goal-pixel, not both");
  const bool serve = !a.serve.empty();
  if (!serve && !a.token.empty()) throw Error("--token is for --serve: give --serve ADDR:PORT too");
  if (!(a.speed > 0 && a.speed <= 100)) throw Error(fmt::format("--speed {}: must be in (0, 100]", a.speed));
  // Served, the robot is driven from the page: it waits for a goal unless one is given, and waits for
  // the next after reaching one; no time limit unless one is given.
  if (!serve && !a.wait_for_goals) s.goal = s.world.goal;
  if (serve || a.wait_for_goals) {
    o.wait_for_goals = true;
    if (!a.time_limit_given) o.survive.time_limit_s = 1e9;
  }
  if (!a.goal.empty()) s.goal = parsePoint(a.goal, "--goal");
  if (!a.goal_pixel.empty()) {
    const auto [u, v] = parsePixel(a.goal_pixel);
    s.goal = mission::goalFromPixel(s.world, o, u, v, a.seed);
    fmt::print("goal from pixel ({}, {}): world ({:.2f}, {:.2f})\n", u, v, s.goal->x(), s.goal->y());
  }
  if (s.goal) mission::requireFreeSpot(s.world, *s.goal, a.goal_pixel.empty() ? "--goal" : "--goal-pixel");
  if (a.robot == "sim") {
    if (!a.camera.empty() || !a.calib.empty()) throw Error("--camera and --calib are for a real robot: give --robot serial:PATH too");
  } else {
    s.devices = robotDevices(a, config.robot);
    if (!a.goal_pixel.empty()) {
      throw Error("--goal-pixel picks from the simulator's start view: with --robot serial, give --goal, or --serve "
                  "and click the image");
    }
  }
  return s;
}

io::mcap::KeyValues runInfo(const RunArgs& a, const RunSetup& s) {
  io::mcap::KeyValues info{
      {"program", "stereonav 0.1.0"},
      {"robot", a.robot},
      {"world", a.world},
      {"world_name", s.world.name},
      {"seed", fmt::format("{}", a.seed)},
      {"goal", s.goal ? fmt::format("{},{}", s.goal->x(), s.goal->y()) : ""},
      {"wait_for_goals", s.options.wait_for_goals ? "true" : "false"},
      {"goal_threshold_m", fmt::format("{}", a.goal_threshold_m)},
      {"time_limit_s", fmt::format("{}", s.options.survive.time_limit_s)},
      {"estimator", a.estimator},
      {"matcher", a.matcher},
      {"planner", a.planner},
      {"averaging_distance_m", fmt::format("{}", a.complex.averaging_distance_m)},
      {"gate_rad", fmt::format("{}", a.complex.gate_rad)},
      {"follow_trend", a.complex.follow_trend ? "true" : "false"},
      {"config", a.config},
      {"config_yaml", a.config_yaml.empty() && !a.config.empty() ? fileText(a.config) : a.config_yaml}};
  // A world file travels with the log (a built-in or random world is made again from its name).
  if (!a.world_yaml.empty())
    info["world_yaml"] = a.world_yaml;
  else if (!sim::builtinWorldText(a.world) && a.world.rfind("random:", 0) != 0)
    info["world_yaml"] = fileText(a.world);
  return info;
}

RunArgs runArgsFromInfo(const io::mcap::KeyValues& info, const std::string& log_name) {
  const auto get = [&](const char* key) -> const std::string& {
    const auto it = info.find(key);
    if (it == info.end()) {
      throw Error(fmt::format("{}: the log's '{}' record has no '{}' (was it recorded by stereonav run --record?)",
                              log_name, "stereonav.run", key));
    }
    return it->second;
  };
  const auto number = [&](const char* key) {
    const std::string& text = get(key);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0')
      throw Error(fmt::format("{}: '{}' = '{}' is not a number", log_name, key, text));
    return v;
  };
  get("robot");  // any robot's run replays from its sensor frames; the replay itself opens none
  RunArgs a;
  a.world = get("world");
  if (const auto it = info.find("world_yaml"); it != info.end()) a.world_yaml = it->second;
  a.seed = static_cast<std::uint64_t>(number("seed"));
  a.goal = get("goal");
  a.goal_threshold_m = number("goal_threshold_m");
  a.time_limit_s = number("time_limit_s");
  a.time_limit_given = true;
  a.estimator = get("estimator");
  if (const auto it = info.find("matcher"); it != info.end()) a.matcher = it->second;  // older logs: sad
  a.planner = "paper";  // older logs: the paper's rule
  if (const auto it = info.find("planner"); it != info.end()) a.planner = it->second;
  a.complex.averaging_distance_m = number("averaging_distance_m");
  a.complex.gate_rad = number("gate_rad");
  a.complex.follow_trend = get("follow_trend") == "true";
  a.config_yaml = get("config_yaml");
  a.wait_for_goals = get("wait_for_goals") == "true";
  return a;
}

io::mcap::KeyValues outcomeInfo(const mission::MissionOutcome& m) {
  io::mcap::KeyValues info{{"status", std::string(behavior::toString(m.result.status))},
                           {"reason", m.result.reason},
                           {"time_s", fmt::format("{}", m.result.time_s)},
                           {"has_truth", m.has_truth ? "true" : "false"}};
  if (m.has_truth) {
    info["goal_error_m"] = fmt::format("{}", m.goal_error_m);
    info["est_error_m"] = fmt::format("{}", m.est_error_m);
    info["path_length_m"] = fmt::format("{}", m.path_length_m);
    info["collision"] = m.collision ? fmt::format("{} at {},{} at {} s", m.collision->what, m.collision->where.x(),
                                                  m.collision->where.y(), m.collision->time_s)
                                    : "";
  }
  return info;
}

void printOutcome(const mission::MissionOutcome& m, const behavior::MissionOptions& o) {
  const auto& r = m.result;
  fmt::print("\n{:<22} {}\n", "status",
             fmt::format("{}{}", behavior::toString(r.status), m.success() ? " (success)" : ""));
  fmt::print("{:<22} {}\n", "reason", r.reason);
  if (m.faults_injected > 0) fmt::print("{:<22} {} readings, cycles or commands changed (docs/faults.md)\n", "faults injected", m.faults_injected);
  // A real robot has no truth: what only the truth can say is said to be unknown.
  const auto truth = [&m](double v) { return m.has_truth ? fmt::format("{:.3f} m", v) : std::string("unknown"); };
  fmt::print("{:<22} {} (true distance from the goal at the stop)\n", "goal error", truth(m.goal_error_m));
  fmt::print("{:<22} {} (estimated vs true position; {}, compass readings {} used, {} rejected{}{}{})\n",
             "positioning error", truth(m.est_error_m), positioning::toString(o.estimator), r.compass_used, r.compass_rejected,
             r.compass_calibrated ? "" : ", compass NOT calibrated",
             positioning::usesCamera(o.estimator)
                 ? fmt::format("; camera heading changes {} used, {} rejected{}", r.visual_used, r.visual_rejected,
                               r.slip_corrections > 0 ? fmt::format("; wheels slipped: travel corrected {:.3f} m over {} "
                                                                    "camera intervals", r.slip_corrected_m, r.slip_corrections)
                                                      : std::string())
                 : std::string(),
             r.map_fixes_used + r.map_fixes_rejected > 0
                 ? fmt::format("; map fixes {} used, {} rejected", r.map_fixes_used, r.map_fixes_rejected)
                 : std::string());
  fmt::print("{:<22} {}\n", "collisions",
             !m.has_truth ? std::string("unknown (no truth; the bumper ends a mission it feels)")
             : m.collision ? fmt::format("1 ({} at {:.2f}, {:.2f})", m.collision->what, m.collision->where.x(),
                                       m.collision->where.y())
                         : std::string("0"));
  const sim::PeopleEvents& people = m.people;
  if (people.stops_robot_standing + people.stops_robot_moving > 0 || std::isfinite(people.closest_m)) {
    fmt::print("{:<22} {} stopped at the robot while it stood, {} while it moved; the nearest came {:.2f} m from the body\n",
               "people", people.stops_robot_standing, people.stops_robot_moving, people.closest_m);
  }
  if (r.pairs_out_of_sync > 0 || r.moving_seen > 0 || r.wheel_stalls > 0 || r.moving_tracks > 0) {
    fmt::print("{:<22} {} stereo pairs out of sync (left out), {} frames saw something come into the way, {} moving "
               "thing{} tracked, {} wheel stalls\n",
               "camera and wheels", r.pairs_out_of_sync, r.moving_seen, r.moving_tracks, r.moving_tracks == 1 ? "" : "s",
               r.wheel_stalls);
  }
  if (r.looks_at_lost > 0) fmt::print("{:<22} {} looks where a person stood\n", "people", r.looks_at_lost);
  if (r.looks_after_standing > 0)
    fmt::print("{:<22} {} looks where the turn after a stand went\n", "people", r.looks_after_standing);
  fmt::print("{:<22} {:.2f} m driven{}, shortest {}; SPL {:.3f}\n", "path", m.path_length_m,
             m.has_truth ? "" : " (estimated)",
             m.shortest_m ? fmt::format("{:.2f} m", *m.shortest_m) : std::string("none"), m.spl());
  fmt::print("{:<22} {:.1f} s {} in {:.1f} s wall, {} cycles, {} frames, {} recoveries{}\n", "time", r.time_s,
             m.has_truth ? "simulated" : "of robot time", m.wall_s, r.cycles, r.frames, r.recoveries,
             r.clock_resets == 0   ? std::string()
             : r.clock_resets == 1 ? std::string("; the robot's clock jumped back once (a new epoch)")
                                   : fmt::format("; the robot's clock jumped back {} times (each a new epoch)", r.clock_resets));
  fmt::print(
      "{:<22} {:.2f} ms mean, {:.2f} ms worst; per frame: match {:.2f}, grid {:.2f}, evaluate {:.2f}, fuse {:.2f}, "
      "route {:.2f}, plan {:.3f} ms\n",
      "cycle", r.mean_cycle_ms, r.worst_cycle_ms, r.mean_frame.match_ms, r.mean_frame.grid_ms, r.mean_frame.evaluate_ms,
      r.mean_fuse_ms, r.mean_route_ms, r.mean_frame.plan_ms);
}

}  // namespace stereonav::app
