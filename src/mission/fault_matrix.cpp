#include "stereonav/mission/fault_matrix.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/csv.hpp"
#include "stereonav/io/json.hpp"

namespace stereonav::mission {
namespace {

/// A case's spec from a flag's words.
robot::FaultSpec specOf(const char* fault) { return robot::FaultSpec{.faults = {robot::parseFaultFlag(fault)}, .seed = std::nullopt}; }

/// Watches a mission's estimated poses.
class PoseCheck final : public behavior::MissionObserver {
 public:
  void onCycle(const behavior::CycleRecord& c) override {
    finite = finite && std::isfinite(c.estimated.x_m) && std::isfinite(c.estimated.y_m) && std::isfinite(c.estimated.yaw_rad);
  }
  bool finite = true;
};

/// A JSON number, or null where there is none (every mission of a case crashed).
std::string jsonNumber(double v) { return std::isfinite(v) ? fmt::format("{:.4f}", v) : "null"; }

}  // namespace

std::vector<FaultCase> faultMatrixCases() {
  // Severities: "low" is what a robot meets on a bad day, "high" a sensor failing for good or a
  // fault several times as often. Times are the robot's clock: the calibration turn ends near 12 s.
  // (An initializer_list here would dangle: its array lives only as long as the full expression.)
  const std::vector<std::array<const char*, 3>> table = {
      {"compass_spike", "compass_spike:share=0.05", "compass_spike:share=0.3"},
      {"compass_dropout", "compass_dropout:share=0.5", "compass_dropout:from_s=10"},
      {"compass_stuck", "compass_stuck:from_s=15,to_s=35", "compass_stuck:from_s=15"},
      {"encoder_glitch", "encoder_glitch:share=0.01", "encoder_glitch:share=0.05"},
      {"encoder_dropout", "encoder_dropout:share=0.1", "encoder_dropout:share=0.3"},
      {"encoder_wrap", "encoder_wrap:magnitude=2000", "encoder_wrap:magnitude=5"},
      {"wheel_slip", "wheel_slip:from_s=15,to_s=25,magnitude=0.2", "wheel_slip:from_s=15,to_s=35,magnitude=0.5"},
      {"wheel_stall", "wheel_stall:from_s=15,to_s=16", "wheel_stall:from_s=15,to_s=18"},
      {"camera_drop", "camera_drop:share=0.2", "camera_drop:share=0.5"},
      {"camera_black", "camera_black:share=0.05", "camera_black:from_s=15,to_s=25"},
      {"camera_overexposed", "camera_overexposed:share=0.1", "camera_overexposed:share=0.5"},
      {"camera_blur", "camera_blur:share=0.5,magnitude=5", "camera_blur:magnitude=15"},
      {"camera_lost", "camera_lost:from_s=15,to_s=20", "camera_lost:from_s=15,to_s=35"},
      {"camera_desync", "camera_desync:share=0.1", "camera_desync:share=0.5"},
      {"clock_jitter", "clock_jitter:magnitude=0.005", "clock_jitter:magnitude=0.02"},
      {"clock_backwards", "clock_backwards:from_s=15,magnitude=0.5", "clock_backwards:from_s=15,magnitude=5"},
      {"command_latency", "command_latency:magnitude=0.1", "command_latency:magnitude=0.3"},
      {"bumper_chatter", "bumper_chatter:share=0.005", "bumper_chatter:share=0.03"},
  };
  std::vector<FaultCase> cases{{"none", "-", {}}};
  for (const auto& [name, low, high] : table) {
    cases.push_back({name, "low", specOf(low)});
    cases.push_back({name, "high", specOf(high)});
  }
  return cases;
}

std::vector<FaultCase> selectFaultCases(const std::vector<FaultCase>& cases, const std::string& kinds,
                                        const std::string& severity) {
  if (severity != "low" && severity != "high" && severity != "both")
    throw Error(fmt::format("--severity '{}': write low, high or both", severity));
  std::vector<std::string> wanted;
  for (std::size_t start = 0; !kinds.empty() && start <= kinds.size();) {
    const std::size_t comma = kinds.find(',', start);
    const std::string name = kinds.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!robot::faultKindFromString(name))
      throw Error(fmt::format("--kinds: '{}' is not a fault kind; the kinds: {}", name, robot::faultKindNames()));
    wanted.push_back(name);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::vector<FaultCase> out;
  for (const FaultCase& c : cases) {
    const bool kind_ok = c.fault == "none" || wanted.empty() || std::find(wanted.begin(), wanted.end(), c.fault) != wanted.end();
    const bool severity_ok = c.fault == "none" || severity == "both" || c.severity == severity;
    if (kind_ok && severity_ok) out.push_back(c);
  }
  return out;
}

std::vector<FaultMissionRow> runFaultMatrix(const std::vector<BenchMission>& worlds, const std::vector<FaultCase>& cases,
                                            const behavior::MissionOptions& options, int jobs,
                                            const FaultMatrixProgress& progress) {
  const std::size_t total = worlds.size() * cases.size();
  std::vector<FaultMissionRow> rows(total);
  std::size_t done = 0;
  std::mutex lock_progress;
  runInParallel(total, jobs, [&](std::size_t i) {
    const FaultCase& fc = cases[i / worlds.size()];
    const BenchMission& m = worlds[i % worlds.size()];
    FaultMissionRow& r = rows[i];
    r.fault = fc.fault;
    r.severity = fc.severity;
    r.row.world = m.name;
    r.row.seed = m.seed;
    PoseCheck poses;
    try {
      const MissionOutcome o = simulateMission(m.world, m.world.goal, options,
                                               SimulatedMissionOptions{.seed = m.seed, .keep_track = false, .observers = {&poses},
                                                                       .control = nullptr, .on_truth = {}, .wrap_io = {},
                                                                       .faults = fc.spec});
      r.row = BenchRow::of(m.name, m.seed, o);
      r.injected = o.faults_injected;
      r.reason = o.result.reason;
      r.compass_rejected = o.result.compass_rejected;
      r.visual_rejected = o.result.visual_rejected;
      r.poses_finite = poses.finite && std::isfinite(o.est_error_m);
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    const std::lock_guard<std::mutex> lock(lock_progress);
    ++done;
    if (progress) progress(done, total, r);
  });
  return rows;
}

std::vector<FaultCell> summarizeFaultMatrix(const std::vector<FaultMissionRow>& rows, const std::vector<FaultCase>& cases) {
  std::vector<FaultCell> cells;
  for (const FaultCase& c : cases) {
    FaultCell cell;
    cell.fault = c.fault;
    cell.severity = c.severity;
    cell.spec = robot::describeFaults(c.spec);
    std::vector<double> est, goal;
    std::map<std::string, int> statuses;
    double injected = 0;
    for (const FaultMissionRow& r : rows) {
      if (r.fault != c.fault || r.severity != c.severity) continue;
      ++cell.missions;
      cell.crashes += !r.error.empty();
      cell.nan_poses += !r.poses_finite;
      if (!r.error.empty()) {
        ++statuses["crash"];
        continue;
      }
      cell.successes += r.row.success;
      cell.collisions += r.row.collision;
      est.push_back(r.row.est_error_m);
      goal.push_back(r.row.goal_error_m);
      injected += static_cast<double>(r.injected);
      ++statuses[std::string(behavior::toString(r.row.status))];
    }
    cell.success_rate = cell.missions ? static_cast<double>(cell.successes) / cell.missions : 0.0;
    cell.median_est_error_m = percentile(est, 0.5);
    cell.median_goal_error_m = percentile(goal, 0.5);
    cell.mean_injected = est.empty() ? 0.0 : injected / static_cast<double>(est.size());
    for (const auto& [status, n] : statuses) cell.statuses += fmt::format("{}{} {}", cell.statuses.empty() ? "" : ", ", status, n);
    cells.push_back(cell);
  }
  return cells;
}

namespace {

/// Success by fault (rows) and severity (columns): red at 0 %, amber at 50 %, green at 100 %; a
/// cell with a collision, a NaN pose or a crash says so.
cv::Mat heatMap(const std::vector<FaultCell>& cells, const std::string& worlds_spec) {
  std::vector<std::string> faults;
  for (const FaultCell& c : cells)
    if (std::find(faults.begin(), faults.end(), c.fault) == faults.end()) faults.push_back(c.fault);
  constexpr int kLabel = 190, kCell = 150, kRow = 30, kTop = 64;
  const int columns = 2;
  cv::Mat img(kTop + kRow * static_cast<int>(faults.size()) + 34, kLabel + columns * kCell + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto text = [&img](const std::string& s, cv::Point at, double scale, const cv::Scalar& colour, int thick = 1) {
    cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thick, cv::LINE_AA);
  };
  text("fault-matrix: success by fault and severity", {8, 22}, 0.55, {0, 0, 0}, 1);
  text(fmt::format("worlds {}; c = collisions, n = NaN poses, x = crashes", worlds_spec), {8, 42}, 0.42, {80, 80, 80});
  text("low", {kLabel + kCell / 2 - 14, kTop - 6}, 0.5, {0, 0, 0});
  text("high", {kLabel + kCell + kCell / 2 - 18, kTop - 6}, 0.5, {0, 0, 0});
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const int y = kTop + kRow * static_cast<int>(k);
    text(faults[k], {8, y + 20}, 0.45, {0, 0, 0});
    for (const FaultCell& c : cells) {
      if (c.fault != faults[k]) continue;
      const int col = c.severity == "high" ? 1 : 0;
      const int span = c.fault == "none" ? 2 : 1;  // the baseline spans both columns
      const double s = c.success_rate;
      // BGR: red (0, 0, 220) -> amber (0, 190, 250) -> green (60, 180, 60).
      const cv::Scalar colour = s < 0.5 ? cv::Scalar(0, 380 * s, 220 + 60 * s)
                                        : cv::Scalar(120 * (s - 0.5), 190 - 20 * (s - 0.5), 250 - 380 * (s - 0.5));
      const cv::Rect box(kLabel + col * kCell + 1, y + 1, kCell * span - 2, kRow - 2);
      cv::rectangle(img, box, colour, cv::FILLED);
      std::string label = fmt::format("{:.0f} %", 100 * s);
      if (c.collisions) label += fmt::format("  {}c", c.collisions);
      if (c.nan_poses) label += fmt::format("  {}n", c.nan_poses);
      if (c.crashes) label += fmt::format("  {}x", c.crashes);
      text(label, {box.x + 8, y + 20}, 0.48, {0, 0, 0}, 1);
    }
  }
  return img;
}

}  // namespace

void writeFaultMatrix(const std::filesystem::path& dir, const std::vector<FaultMissionRow>& rows,
                      const std::vector<FaultCell>& cells, const std::string& worlds_spec) {
  std::string missions =
      "fault,severity,world,seed,status,success,collision,poses_finite,crashed,goal_error_m,est_error_m,time_s,recoveries,"
      "injected,compass_rejected,visual_rejected,reason\n";
  for (const FaultMissionRow& r : rows) {
    missions += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.fault, r.severity, io::csvField(r.row.world),
                            r.row.seed, r.error.empty() ? std::string(behavior::toString(r.row.status)) : "crash",
                            r.row.success ? 1 : 0, r.row.collision ? 1 : 0, r.poses_finite ? 1 : 0, r.error.empty() ? 0 : 1,
                            r.row.goal_error_m, r.row.est_error_m, r.row.time_s, r.row.recoveries, r.injected,
                            r.compass_rejected, r.visual_rejected, io::csvField(r.error.empty() ? r.reason : r.error));
  }
  std::string matrix =
      "fault,severity,spec,missions,success_rate,successes,collisions,nan_poses,crashes,median_est_error_m,"
      "median_goal_error_m,mean_injected,statuses\n";
  std::string json = fmt::format("{{\n  \"worlds\": {},\n  \"cases\": [\n", io::jsonString(worlds_spec));
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const FaultCell& c = cells[k];
    matrix += fmt::format("{},{},{},{},{:.4f},{},{},{},{},{:.4f},{:.4f},{:.1f},{}\n", c.fault, c.severity, io::csvField(c.spec),
                          c.missions, c.success_rate, c.successes, c.collisions, c.nan_poses, c.crashes,
                          c.median_est_error_m, c.median_goal_error_m, c.mean_injected, io::csvField(c.statuses));
    json += fmt::format(
        "    {{\"fault\": {}, \"severity\": {}, \"spec\": {}, \"missions\": {}, \"success_rate\": {:.4f}, \"collisions\": {}, "
        "\"nan_poses\": {}, \"crashes\": {}, \"median_est_error_m\": {}, \"median_goal_error_m\": {}, "
        "\"mean_injected\": {:.1f}, \"statuses\": {}}}{}\n",
        io::jsonString(c.fault), io::jsonString(c.severity), io::jsonString(c.spec), c.missions, c.success_rate, c.collisions,
        c.nan_poses, c.crashes, jsonNumber(c.median_est_error_m), jsonNumber(c.median_goal_error_m), c.mean_injected,
        io::jsonString(c.statuses),
        k + 1 < cells.size() ? "," : "");
  }
  json += "  ]\n}\n";
  std::vector<std::uint8_t> png;
  cv::imencode(".png", heatMap(cells, worlds_spec), png);
  io::ensureDirectory(dir);
  io::writeFileAtomically(dir / "missions.csv", missions);
  io::writeFileAtomically(dir / "matrix.csv", matrix);
  io::writeFileAtomically(dir / "matrix.json", json);
  io::writeFileAtomically(dir / "matrix.png", std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace stereonav::mission
