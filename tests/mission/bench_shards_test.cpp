// bench-nav's reports read back without loss, and shards merged into exactly the whole run's files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "stereonav/core/error.hpp"
#include "stereonav/mission/bench.hpp"
#include "test_support.hpp"

namespace stereonav::mission {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Rows as a run writes them, with numbers that 4 decimals would not keep.
std::vector<BenchRow> someRows(const std::vector<std::string>& names) {
  std::vector<BenchRow> rows;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const double x = static_cast<double>(i) + 1.0 / 3.0;
    BenchRow r{.world = names[i],
               .seed = i + 1,
               .status = i % 3 == 2 ? behavior::MissionStatus::kTimeout : behavior::MissionStatus::kReached,
               .success = i % 3 != 2,
               .collision = i == 4,
               .goal_error_m = 0.1 + 0.2 * x,
               .est_error_m = x * 1e-7,
               .path_length_m = 7.0 / 3.0 + x,
               .shortest_m = i == 1 ? std::nullopt : std::optional<double>(std::sqrt(2.0) * x),
               .spl = 1.0 / (1.0 + x),
               .time_s = 12.3 * x,
               .cycles = static_cast<int>(100 + i),
               .frames = static_cast<int>(10 + i),
               .recoveries = static_cast<int>(i % 2),
               .mean_cycle_ms = 0.7 / x,
               .worst_cycle_ms = 3.1 * x,
               .wall_s = 1e5 / x};
    rows.push_back(r);
  }
  return rows;
}

BenchSetup setupOf(const std::string& spec, BenchShard shard = {}) {
  return BenchSetup{.worlds_spec = spec, .estimator = "complex_vo", .matcher = "sad", .config_path = "", .faults = "", .shard = shard};
}

/// Writes shard k/n of `rows` (a run of `spec`) to dir/k.
std::filesystem::path writeShard(const std::filesystem::path& dir, const std::string& spec,
                                 const std::vector<BenchRow>& rows, BenchShard shard, BenchSetup setup) {
  std::vector<BenchRow> part;
  for (const std::size_t i : shardMissions(rows.size(), shard)) part.push_back(rows[i]);
  setup.worlds_spec = spec;
  setup.shard = shard;
  const std::filesystem::path out = dir / std::to_string(shard.index);
  writeBenchReport(out, part, summarizeBench(part), setup);
  return out;
}

TEST(BenchShards, ParseShard) {
  EXPECT_EQ(parseShard("3/8").index, 3);
  EXPECT_EQ(parseShard("3/8").count, 8);
  EXPECT_TRUE(parseShard("1/1").whole());
  for (const char* bad : {"0/4", "5/4", "4", "a/b", "1/", "/3", "-1/4", "1/20000", "2/4/8", " 1/4"}) {
    try {
      parseShard(bad);
      ADD_FAILURE() << bad << " was taken";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("write K/N"), std::string::npos) << e.what();
    }
  }
}

TEST(BenchShards, EveryMissionInExactlyOneShard) {
  for (const std::size_t total : {0u, 1u, 5u, 50u}) {
    for (const int n : {1, 2, 3, 7, 60}) {
      std::vector<int> seen(total, 0);
      for (int k = 1; k <= n; ++k)
        for (const std::size_t i : shardMissions(total, BenchShard{.index = k, .count = n})) ++seen.at(i);
      for (const int count : seen) EXPECT_EQ(count, 1) << total << " missions in " << n << " shards";
    }
  }
  // Neighbouring seeds go to different shards.
  EXPECT_EQ(shardMissions(10, BenchShard{.index = 2, .count = 4}), (std::vector<std::size_t>{1, 5, 9}));
}

TEST(BenchShards, ResultsReadBackWithoutLoss) {
  const std::filesystem::path tmp = test::freshTempDir("ResultsReadBackWithoutLoss");
  std::vector<BenchRow> rows = someRows(expandWorlds("random:1..5"));
  rows[3].world = "worlds/a \"pen\", narrow.yaml";  // a comma and quotes, as a file name may have
  writeBenchReport(tmp, rows, summarizeBench(rows), setupOf("random:1..5"));
  EXPECT_EQ(readBenchResults(tmp), rows);
  const BenchSetup back = readBenchSetup(tmp);
  EXPECT_EQ(back.worlds_spec, "random:1..5");
  EXPECT_EQ(back.estimator, "complex_vo");
  EXPECT_TRUE(back.shard.whole());
}

TEST(BenchShards, MergeEqualsTheWholeRunByteForByte) {
  const std::filesystem::path tmp = test::freshTempDir("MergeEqualsTheWholeRunByteForByte");
  const std::string spec = "random:3..12:hard";
  const std::vector<BenchRow> rows = someRows(expandWorlds(spec));
  const BenchSetup whole = BenchSetup{.worlds_spec = spec, .estimator = "ekf_vo", .matcher = "sgm",
                                      .config_path = "my robot.yaml", .faults = "camera_black:share=0.1;seed=3", .shard = {}};
  writeBenchReport(tmp / "whole", rows, summarizeBench(rows), whole);
  for (const int n : {1, 3, 4}) {
    std::vector<std::filesystem::path> dirs;
    for (int k = n; k >= 1; --k)  // in any order
      dirs.push_back(writeShard(tmp / fmt::format("n{}", n), spec, rows, BenchShard{.index = k, .count = n}, whole));
    if (n == 1) {
      // A run in one shard is a whole run: nothing to merge.
      EXPECT_THROW(mergeBenchShards(dirs), Error);
      continue;
    }
    const MergedBench merged = mergeBenchShards(dirs);
    EXPECT_EQ(merged.rows, rows);
    const std::filesystem::path out = tmp / fmt::format("merged{}", n);
    writeBenchReport(out, merged.rows, summarizeBench(merged.rows), merged.setup);
    EXPECT_EQ(slurp(out / "results.csv"), slurp(tmp / "whole" / "results.csv")) << n << " shards";
    EXPECT_EQ(slurp(out / "summary.json"), slurp(tmp / "whole" / "summary.json")) << n << " shards";
  }
}

void expectMergeError(const std::vector<std::filesystem::path>& dirs, const std::string& says) {
  try {
    mergeBenchShards(dirs);
    ADD_FAILURE() << "merged; expected an error saying: " << says;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
}

TEST(BenchShards, MergeRefusesWhatIsNotOneWholeSetOfShards) {
  const std::filesystem::path tmp = test::freshTempDir("MergeRefusesWhatIsNotOneWholeSetOfShards");
  const std::string spec = "random:1..9";
  const std::vector<BenchRow> rows = someRows(expandWorlds(spec));
  const BenchSetup setup = setupOf(spec);
  const auto shard = [&](int k, int n, const std::string& where, BenchSetup s) {
    return writeShard(tmp / where, s.worlds_spec, rows, BenchShard{.index = k, .count = n}, s);
  };
  const auto s1 = shard(1, 3, "a", setup), s2 = shard(2, 3, "a", setup), s3 = shard(3, 3, "a", setup);
  expectMergeError({s1, s3}, "shard 2/3 is missing");
  expectMergeError({s1, s2, s3, s2}, "are both shard 2/3");
  BenchSetup other = setup;
  other.estimator = "ekf";
  expectMergeError({s1, s2, shard(3, 3, "other", other)}, "a shard of another run");
  BenchSetup faulty = setup;
  faulty.faults = "compass_spike";
  expectMergeError({s1, shard(2, 3, "faulty", faulty), s3}, "a shard of another run");
  expectMergeError({s1, s2, shard(3, 4, "four", setup)}, "a shard of another run");
  writeBenchReport(tmp / "whole", rows, summarizeBench(rows), setup);
  expectMergeError({s1, tmp / "whole"}, "is a whole bench-nav run");
  expectMergeError({s1, s2, tmp / "nowhere"}, "no such file");
  expectMergeError({}, "name the shards' directories");

  // A shard whose run stopped early, a row of another mission, a broken number, broken JSON.
  const std::filesystem::path cut = shard(3, 3, "cut", setup);
  std::string csv = slurp(cut / "results.csv");
  std::ofstream(cut / "results.csv", std::ios::binary) << csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1);
  expectMergeError({s1, s2, cut}, "did that shard's run end?");
  const std::filesystem::path swapped = shard(3, 3, "swapped", setup);
  std::vector<BenchRow> wrong = readBenchResults(swapped);
  std::swap(wrong[0], wrong[1]);
  writeBenchReport(swapped, wrong, summarizeBench(wrong), BenchSetup{setup.worlds_spec, setup.estimator, setup.matcher,
                                                                    setup.config_path, "", BenchShard{3, 3}});
  expectMergeError({s1, s2, swapped}, "but shard 3/3's mission there is 3 in random:3");
  const std::filesystem::path broken = shard(1, 3, "broken", setup);  // missions 1, 4, 7: reached
  csv = slurp(broken / "results.csv");
  csv.replace(csv.find(",reached,") + 11, 1, "x");
  std::ofstream(broken / "results.csv", std::ios::binary) << csv;
  expectMergeError({broken, s2, s3}, "is not a number");
  std::ofstream(broken / "summary.json", std::ios::binary) << "{\"worlds\": ";
  expectMergeError({broken, s2, s3}, "not JSON");
}

}  // namespace
}  // namespace stereonav::mission
