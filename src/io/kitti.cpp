#include "stereonav/io/kitti.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io {

RectifiedGeometry readKittiCalibration(const std::filesystem::path& path, int width_px, int height_px) {
  std::ifstream in(path);
  if (!in) throw Error(fmt::format("{}: cannot read the KITTI calibration", path.string()));
  // Rows `P0: ...`, `P1: ...` (KITTI's files), or bare rows of 12 numbers: the first P0, the second P1.
  std::map<std::string, std::array<double, 12>> rows;
  int bare = 0;
  std::string line;
  for (int number = 1; std::getline(in, line) && number <= 100; ++number) {
    std::string key;
    std::string values_text = line;
    if (const std::size_t colon = line.find(':'); colon != std::string::npos) {
      key = line.substr(0, colon);
      values_text = line.substr(colon + 1);
      if (key != "P0" && key != "P1") continue;
    } else {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      key = bare == 0 ? "P0" : bare == 1 ? "P1" : "";
      ++bare;
      if (key.empty()) continue;
    }
    std::istringstream values(values_text);
    std::array<double, 12> p{};
    for (double& v : p) {
      if (!(values >> v) || !std::isfinite(v)) {
        throw Error(
            fmt::format("{}:{}: row {} needs 12 numbers (a 3x4 projection matrix)", path.string(), number, key));
      }
    }
    rows[key] = p;
  }
  for (const char* key : {"P0", "P1"}) {
    if (!rows.count(key)) {
      throw Error(fmt::format("{}: no row {} (KITTI's calib.txt: P0 then P1, 12 numbers each)", path.string(), key));
    }
  }
  const auto& p0 = rows["P0"];
  const auto& p1 = rows["P1"];
  RectifiedGeometry g;
  g.width_px = width_px;
  g.height_px = height_px;
  g.focal_px = p0[0];
  g.cx_px = p0[2];
  g.cy_px = p0[6];
  g.baseline_m = p1[0] > 0 ? -p1[3] / p1[0] : 0.0;
  g.doffs_px = p1[2] - p0[2];
  if (!(g.focal_px > 0) || !(g.baseline_m > 0)) {
    throw Error(fmt::format("{}: P0/P1 give focal {} px and baseline {} m; both must be > 0", path.string(), g.focal_px,
                            g.baseline_m));
  }
  return g;
}

}  // namespace stereonav::io
