#include "stereonav/io/wheel_commands.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io {

void forEachCsvRow(const std::string& path, const char* flag, const char* header,
                   const std::function<void(const std::string&, int)>& row) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{} '{}': no such file or not readable", flag, path));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#' || line.starts_with(header)) continue;
    row(line, n);
  }
}

std::vector<WheelCommand> readWheelCommands(const std::string& path, const char* flag) {
  std::vector<WheelCommand> out;
  forEachCsvRow(path, flag, "duration", [&](const std::string& line, int n) {
    std::istringstream row(line);
    WheelCommand c;
    char k1 = 0, k2 = 0;
    if (!(row >> c.duration_s >> k1 >> c.left_mps >> k2 >> c.right_mps) || k1 != ',' || k2 != ',' ||
        !(c.duration_s > 0) || !std::isfinite(c.left_mps) || !std::isfinite(c.right_mps)) {
      throw Error(fmt::format("{} '{}' line {}: expected duration_s,left_mps,right_mps with duration > 0", flag, path, n));
    }
    out.push_back(c);
  });
  if (out.empty()) throw Error(fmt::format("{} '{}': no command rows (duration_s,left_mps,right_mps)", flag, path));
  return out;
}

}  // namespace stereonav::io
