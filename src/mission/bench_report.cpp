// bench-nav's reports (results.csv, summary.json), read back without loss, and the merge of shards.
#include <algorithm>
#include <charconv>
#include <fstream>
#include <iterator>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/csv.hpp"
#include "stereonav/io/text_file.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/mission/bench.hpp"

namespace stereonav::mission {
namespace {

constexpr std::string_view kResultsHeader =
    "world,seed,status,success,goal_error_m,est_error_m,collision,path_length_m,shortest_path_m,spl,time_s,cycles,frames,"
    "recoveries,mean_cycle_ms,worst_cycle_ms,wall_s,person_collision,person_stops_standing,person_stops_moving";
constexpr std::size_t kResultsColumns = 20;

/// `text` split into records of fields (RFC 4180); a record per line outside quotes.
std::vector<std::vector<std::string>> parseCsv(const std::string& text, const std::string& file) {
  std::vector<std::vector<std::string>> records(1, std::vector<std::string>(1));
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    std::string& field = records.back().back();
    if (quoted) {
      if (c != '"') {
        field += c;
      } else if (i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"' && field.empty()) {
      quoted = true;
    } else if (c == ',') {
      records.back().emplace_back();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      records.emplace_back(1);
    } else {
      field += c;
    }
  }
  if (quoted) throw Error(fmt::format("'{}': a quoted field is not closed", file));
  if (records.back().size() == 1 && records.back()[0].empty()) records.pop_back();  // the last line end
  return records;
}

/// Full precision: the shortest text that reads back as the same double.
std::string number(double v) { return fmt::format("{}", v); }

template <typename T>
T parseNumber(const std::string& text, const std::string& file, std::size_t line, std::string_view column) {
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) {
    throw Error(fmt::format("'{}' line {}: {} '{}' is not a number; is this a results.csv that bench-nav wrote?", file,
                            line, column, text));
  }
  return value;
}

behavior::MissionStatus parseStatus(const std::string& text, const std::string& file, std::size_t line) {
  for (int k = 0; k <= static_cast<int>(behavior::MissionStatus::kStopped); ++k) {
    const auto s = static_cast<behavior::MissionStatus>(k);
    if (behavior::toString(s) == text) return s;
  }
  throw Error(fmt::format("'{}' line {}: status '{}' is not a mission status", file, line, text));
}

std::string shardText(const BenchShard& s) { return fmt::format("{}/{}", s.index, s.count); }

std::string describeRun(const BenchSetup& s) {
  return fmt::format("--worlds {} --estimator {} --matcher {} --planner {} --config {} --faults {}, in {} shards", s.worlds_spec,
                     s.estimator, s.matcher, s.planner, s.config_path.empty() ? "(none)" : s.config_path,
                     s.faults.empty() ? "(none)" : s.faults, s.shard.count);
}

}  // namespace

void writeBenchReport(const std::filesystem::path& dir, const std::vector<BenchRow>& rows, const BenchSummary& s,
                      const BenchSetup& setup) {
  std::string csv = std::string(kResultsHeader) + "\n";
  for (const BenchRow& r : rows) {
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", io::csvField(r.world), r.seed,
                       behavior::toString(r.status), r.success ? 1 : 0, number(r.goal_error_m), number(r.est_error_m),
                       r.collision ? 1 : 0, number(r.path_length_m), r.shortest_m ? number(*r.shortest_m) : "",
                       number(r.spl), number(r.time_s), r.cycles, r.frames, r.recoveries, number(r.mean_cycle_ms),
                       number(r.worst_cycle_ms), number(r.wall_s), r.person_collision ? 1 : 0, r.person_stops_standing,
                       r.person_stops_moving);
  }
  const std::string shard = setup.shard.whole() ? "" : fmt::format("  \"shard\": \"{}\",\n", shardText(setup.shard));
  io::ensureDirectory(dir);
  io::writeFileAtomically(dir / "results.csv", csv);
  io::writeFileAtomically(
      dir / "summary.json",
      fmt::format("{{\n  \"worlds\": {},\n{}  \"estimator\": {},\n  \"matcher\": {},\n  \"planner\": {},\n  \"config\": {},\n  \"faults\": {},\n"
                  "  \"missions\": {},\n"
                  "  \"success_rate\": {:.4f},\n  \"success_rate_ci95\": [{:.4f}, {:.4f}],\n  \"collisions\": {},\n"
                  "  \"person_collisions\": {},\n  \"person_stops_standing\": {},\n  \"person_stops_moving\": {},\n"
                  "  \"timeouts\": {},\n  \"unreachable\": {},\n  \"median_goal_error_m\": {:.4f},\n  \"p95_goal_error_m\": {:.4f},\n"
                  "  \"spl\": {:.4f},\n  \"mean_cycle_ms\": {:.4f},\n  \"worst_cycle_ms\": {:.4f}\n}}\n",
                  io::jsonString(setup.worlds_spec), shard, io::jsonString(setup.estimator), io::jsonString(setup.matcher),
                  io::jsonString(setup.planner), io::jsonStringOrNull(setup.config_path), io::jsonStringOrNull(setup.faults), s.missions, s.success_rate, s.success_ci95.lo,
                  s.success_ci95.hi, s.collisions, s.person_collisions, s.person_stops_standing, s.person_stops_moving,
                  s.timeouts, s.unreachable, s.median_goal_error_m, s.p95_goal_error_m,
                  s.spl, s.mean_cycle_ms, s.worst_cycle_ms));
}

std::vector<BenchRow> readBenchResults(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "results.csv";
  const std::string file = path.string();
  // 10 000 missions (the most one --worlds names) of a few hundred bytes each.
  const std::string text = io::readTextFileBounded(path, 64u << 20, "", "give the --out directory of a bench-nav run");
  const std::vector<std::vector<std::string>> records = parseCsv(text, file);
  std::string header;
  for (std::size_t i = 0; !records.empty() && i < records[0].size(); ++i) header += (i ? "," : "") + records[0][i];
  if (header != kResultsHeader)
    throw Error(fmt::format("'{}': the first line is not bench-nav's header ({}...)", file, kResultsHeader.substr(0, 30)));
  std::vector<BenchRow> rows;
  for (std::size_t k = 1; k < records.size(); ++k) {
    const std::vector<std::string>& f = records[k];
    const std::size_t line = k + 1;
    if (f.size() != kResultsColumns)
      throw Error(fmt::format("'{}' line {}: {} fields, bench-nav writes {}", file, line, f.size(), kResultsColumns));
    const auto d = [&](std::size_t i, std::string_view column) { return parseNumber<double>(f[i], file, line, column); };
    const auto n = [&](std::size_t i, std::string_view column) { return parseNumber<int>(f[i], file, line, column); };
    const auto flag = [&](std::size_t i, std::string_view column) {
      const int v = n(i, column);
      if (v != 0 && v != 1) throw Error(fmt::format("'{}' line {}: {} is {}, not 0 or 1", file, line, column, v));
      return v == 1;
    };
    BenchRow r;
    r.world = f[0];
    r.seed = parseNumber<std::uint64_t>(f[1], file, line, "seed");
    r.status = parseStatus(f[2], file, line);
    r.success = flag(3, "success");
    r.goal_error_m = d(4, "goal_error_m");
    r.est_error_m = d(5, "est_error_m");
    r.collision = flag(6, "collision");
    r.path_length_m = d(7, "path_length_m");
    if (!f[8].empty()) r.shortest_m = d(8, "shortest_path_m");
    r.spl = d(9, "spl");
    r.time_s = d(10, "time_s");
    r.cycles = n(11, "cycles");
    r.frames = n(12, "frames");
    r.recoveries = n(13, "recoveries");
    r.mean_cycle_ms = d(14, "mean_cycle_ms");
    r.worst_cycle_ms = d(15, "worst_cycle_ms");
    r.wall_s = d(16, "wall_s");
    r.person_collision = flag(17, "person_collision");
    r.person_stops_standing = n(18, "person_stops_standing");
    r.person_stops_moving = n(19, "person_stops_moving");
    rows.push_back(std::move(r));
  }
  return rows;
}

BenchSetup readBenchSetup(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "summary.json";
  const std::string file = path.string();
  const std::string text = io::readTextFileBounded(path, 1u << 20, "give the --out directory of a bench-nav run");
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw Error(fmt::format("'{}': not JSON; is this a summary.json that bench-nav wrote?", file));
  const auto text_of = [&](const char* key, bool null_allowed) -> std::string {
    const auto it = j.find(key);
    if (it != j.end() && it->is_string()) return it->get<std::string>();
    if (it != j.end() && it->is_null() && null_allowed) return "";
    throw Error(fmt::format("'{}': \"{}\" is missing or not a string; is this a summary.json that bench-nav wrote?", file, key));
  };
  BenchSetup s{.worlds_spec = text_of("worlds", false),
               .estimator = text_of("estimator", false),
               .matcher = j.contains("matcher") ? text_of("matcher", false) : "sad",  // before the key: SAD only
               .config_path = text_of("config", true),
               .faults = j.contains("faults") ? text_of("faults", true) : "",
               .shard = {},
               .planner = j.contains("planner") ? text_of("planner", false) : "paper"};  // before the key: the paper's rule
  if (j.contains("shard")) {
    try {
      s.shard = parseShard(text_of("shard", false));
    } catch (const Error&) {
      throw Error(fmt::format("'{}': \"shard\" '{}' is not K/N", file, j["shard"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
    }
  }
  return s;
}

MergedBench mergeBenchShards(const std::vector<std::filesystem::path>& dirs) {
  if (dirs.empty()) throw Error("bench-nav merge: name the shards' directories, e.g. bench-nav merge shards/* --out merged");
  std::vector<BenchSetup> setups;
  for (const auto& dir : dirs) {
    setups.push_back(readBenchSetup(dir));
    if (setups.back().shard.whole()) {
      throw Error(fmt::format("'{}' is a whole bench-nav run (its summary.json names no shard); merge takes the "
                              "directories that bench-nav --shard K/N wrote",
                              dir.string()));
    }
  }
  const BenchSetup& first = setups.front();
  std::map<int, std::size_t> by_index;  // shard index -> position in dirs
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const BenchSetup& s = setups[k];
    if (s.worlds_spec != first.worlds_spec || s.estimator != first.estimator || s.matcher != first.matcher || s.planner != first.planner ||
        s.config_path != first.config_path || s.faults != first.faults || s.shard.count != first.shard.count) {
      throw Error(fmt::format("'{}' is a shard of another run ({}) than '{}' ({}); merge takes the shards of one run",
                              dirs[k].string(), describeRun(s), dirs[0].string(), describeRun(first)));
    }
    const auto [it, fresh] = by_index.emplace(s.shard.index, k);
    if (!fresh) {
      throw Error(fmt::format("'{}' and '{}' are both shard {}; give each shard once", dirs[it->second].string(),
                              dirs[k].string(), shardText(s.shard)));
    }
  }
  for (int index = 1; index <= first.shard.count; ++index) {
    if (!by_index.contains(index)) {
      throw Error(fmt::format("shard {}/{} is missing: merge needs all {} shards of the run", index, first.shard.count,
                              first.shard.count));
    }
  }
  const std::vector<std::string> names = expandWorlds(first.worlds_spec);
  std::vector<BenchRow> rows(names.size());
  for (const auto& [index, k] : by_index) {
    const std::vector<BenchRow> shard_rows = readBenchResults(dirs[k]);
    const std::vector<std::size_t> expected = shardMissions(names.size(), setups[k].shard);
    const std::string file = (dirs[k] / "results.csv").string();
    if (shard_rows.size() != expected.size()) {
      throw Error(fmt::format("'{}': {} missions, but shard {} of {} has {}; did that shard's run end?", file,
                              shard_rows.size(), shardText(setups[k].shard), names.size(), expected.size()));
    }
    for (std::size_t j = 0; j < expected.size(); ++j) {
      const BenchRow& r = shard_rows[j];
      if (r.seed != expected[j] + 1 || r.world != names[expected[j]]) {
        throw Error(fmt::format("'{}' line {}: mission {} in {}, but shard {}'s mission there is {} in {}", file, j + 2,
                                r.seed, r.world, shardText(setups[k].shard), expected[j] + 1, names[expected[j]]));
      }
      rows[expected[j]] = r;
    }
  }
  BenchSetup whole = first;
  whole.shard = {};
  return MergedBench{.setup = std::move(whole), .rows = std::move(rows)};
}

}  // namespace stereonav::mission
