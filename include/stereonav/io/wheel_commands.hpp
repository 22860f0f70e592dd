#pragma once
// Wheel-command files (docs/formats.md): rows of duration_s,left_mps,right_mps, driven open loop.
#include <functional>
#include <string>
#include <vector>

namespace stereonav::io {

struct WheelCommand {
  double duration_s = 0, left_mps = 0, right_mps = 0;
};

/// Calls row(line, line_number) for each data line of a small CSV file: empty lines, # comments and a
/// header starting with `header` are skipped. `flag` names the option in errors (missing file).
void forEachCsvRow(const std::string& path, const char* flag, const char* header,
                   const std::function<void(const std::string&, int)>& row);

/// A CSV of `duration_s,left_mps,right_mps` rows (a header line and # comments allowed). `flag` names
/// the option in errors. Throws Error naming the file and line.
std::vector<WheelCommand> readWheelCommands(const std::string& path, const char* flag);

}  // namespace stereonav::io
