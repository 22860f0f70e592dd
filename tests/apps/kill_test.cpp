// A run killed (SIGKILL) at random moments leaves the previous run's report intact or a complete new
// one, never a torn file: report.json, report.md, trajectory.csv, map.png and frames/ all of one
// run, and the MCAP log whole (io::atomic_file, mission::writeRunReport, log::Recorder).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_support.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/io/mcap.hpp"

namespace {

namespace fs = std::filesystem;

/// Starts `stereonav ARGS...` with its output thrown away; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv{const_cast<char*>(STEREONAV_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(STEREONAV_CLI, argv.data());
    _exit(127);
  }
  return pid;
}

int waitFor(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

std::vector<std::string> runArgs(const fs::path& world, const fs::path& dir, int seed) {
  return {"run", "--world", world.string(), "--seed", std::to_string(seed), "--out", dir.string(),
          "--record", (dir.parent_path() / "run.mcap").string()};
}

/// Every report file in `dir` is whole and all of them come from one run; returns its seed.
std::uint64_t checkReport(const fs::path& dir) {
  const nlohmann::json report = nlohmann::json::parse(stereonav::test::readTextFile(dir / "report.json"));  // throws when torn
  const std::uint64_t seed = report.at("seed").get<std::uint64_t>();
  const std::string md = stereonav::test::readTextFile(dir / "report.md");
  EXPECT_NE(md.find(", seed " + std::to_string(seed) + "\n"), std::string::npos) << "report.md of another run than report.json";
  EXPECT_NE(md.find("SPL"), std::string::npos) << "report.md cut short";
  const std::string csv = stereonav::test::readTextFile(dir / "trajectory.csv");
  EXPECT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n') << "trajectory.csv cut short";
  std::istringstream lines(csv);
  std::string line, last;
  int rows = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 9) << "trajectory.csv row " << rows << ": " << line;
    ++rows;
    last = line;
  }
  EXPECT_GT(rows, 10);
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), report.at("time_s").get<double>(), 0.051)
      << "trajectory.csv of another run than report.json";
  EXPECT_FALSE(cv::imread((dir / "map.png").string()).empty()) << "map.png torn";
  // The frames report.md shows are there, whole, and no other run's frames are.
  static const std::regex kFrame(R"(frames/(\d{3}_(left|disparity|local_map)\.png))");
  std::set<std::string> listed;
  for (std::sregex_iterator it(md.begin(), md.end(), kFrame), end; it != end; ++it) listed.insert((*it)[1]);
  EXPECT_FALSE(listed.empty());
  std::set<std::string> present;
  for (const auto& e : fs::directory_iterator(dir / "frames")) present.insert(e.path().filename().string());
  EXPECT_EQ(present, listed) << "frames/ holds other frames than report.md shows";
  for (const std::string& f : present) EXPECT_FALSE(cv::imread((dir / "frames" / f).string()).empty()) << f << " torn";
  return seed;
}

/// The log (beside DIR) reads whole (magic at both ends, every record's length, the summary).
void checkLog(const fs::path& dir) {
  const fs::path log = dir.parent_path() / "run.mcap";
  ASSERT_TRUE(fs::exists(log));
  EXPECT_NO_THROW({
    const stereonav::io::mcap::Summary s = stereonav::io::mcap::read(log);
    EXPECT_GT(s.messages, 0u);
  });
}

TEST(KillMidRun, LeavesThePreviousReportOrACompleteNewOne) {
  const fs::path work = fs::temp_directory_path() / "stereonav_kill_test";
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path world = work / "world.yaml", dir = work / "run";
  std::ofstream(world) << "bounds: [0, 0, 5, 4]\nstart: {x: 1, y: 2, yaw_deg: 0}\ngoal: {x: 3.5, y: 2}\n";

  // A first run to the end: the report a later killed run must not tear.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(waitFor(spawn(runArgs(world, dir, 1))), 0);
  const double full_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::uint64_t committed = checkReport(dir);
  ASSERT_EQ(committed, 1u);
  checkLog(dir);

  // Kills spread over the whole run and a little past it (the report's commit comes last).
  stereonav::Rng rng(20261219);
  int kept_old = 0, completed = 0;
  const int kills = 8;
  for (int k = 0; k < kills; ++k) {
    const int seed = 2 + k;
    const double at_s = full_s * rng.uniform(0.05, 1.1);
    const pid_t pid = spawn(runArgs(world, dir, seed));
    std::this_thread::sleep_for(std::chrono::duration<double>(at_s));
    kill(pid, SIGKILL);
    const int status = waitFor(pid);
    SCOPED_TRACE("kill " + std::to_string(k) + " at " + std::to_string(at_s) + " s of " + std::to_string(full_s) + " s");
    const std::uint64_t now = checkReport(dir);
    checkLog(dir);
    if (now == static_cast<std::uint64_t>(seed)) {
      ++completed;  // the run had written its report before the kill
    } else {
      EXPECT_EQ(now, committed) << "neither the previous report nor this run's";
      ++kept_old;
    }
    EXPECT_TRUE(WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) == 0));
    committed = now;
  }
  std::cout << "kills: " << kept_old << " left the previous report, " << completed << " came after a complete new one\n";
  EXPECT_GT(kept_old, 0) << "no kill landed inside a run";
  fs::remove_all(work);
}

}  // namespace
