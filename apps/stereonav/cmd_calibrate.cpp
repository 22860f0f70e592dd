// stereonav calibrate --left 'GLOB' --right 'GLOB' --board 9x6 --square-mm S --out calib.yaml
#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "commands.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/calibration_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/stereo/calibration.hpp"

namespace stereonav::app {
namespace {

struct CalibrateArgs {
  std::string left_glob, right_glob, board = "9x6", out;
  double square_mm = 0;
};

std::vector<std::string> expand(const std::string& pattern, const char* flag) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0)
    for (std::size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  if (files.empty()) throw Error(fmt::format("{} '{}' matches no file (quote the pattern)", flag, pattern));
  std::sort(files.begin(), files.end());
  return files;
}

stereo::ChessboardSpec parseBoard(const std::string& text, double square_mm) {
  stereo::ChessboardSpec b;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> b.inner_cols >> x >> b.inner_rows) || (x != 'x' && x != 'X') || !in.eof()) {
    throw Error(fmt::format("--board '{}': write inner corners as COLSxROWS, e.g. 9x6", text));
  }
  b.square_m = square_mm / 1000.0;
  if (!(square_mm > 0)) throw Error(fmt::format("--square-mm = {}: must be > 0 (the printed square's side)", square_mm));
  b.validate();
  return b;
}

void runCalibrate(const CalibrateArgs& a) {
  const stereo::ChessboardSpec board = parseBoard(a.board, a.square_mm);
  const auto lefts = expand(a.left_glob, "--left"), rights = expand(a.right_glob, "--right");
  if (lefts.size() != rights.size()) {
    throw Error(fmt::format("--left matches {} files but --right matches {}: pairs are taken in sorted order",
                            lefts.size(), rights.size()));
  }
  std::vector<stereo::CalibrationPair> pairs;
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    pairs.push_back({std::filesystem::path(lefts[i]).filename().string() + "+" +
                         std::filesystem::path(rights[i]).filename().string(),
                     io::readGreyImage(lefts[i]), io::readGreyImage(rights[i])});
  }
  const stereo::StereoCalibrationResult result = stereo::calibrateStereo(pairs, board);
  const StereoCalibration& c = result.calibration;
  const std::filesystem::path out(a.out);
  const auto preview = out.parent_path() / (out.stem().string() + "_rectified.png");
  if (!out.parent_path().empty()) io::ensureDirectory(out.parent_path());
  io::writeStereoCalibration(out, c);
  io::writePng(preview, stereo::rectifiedSideBySide(c, pairs.front().left, pairs.front().right));

  fmt::print("calibrated from {} of {} pairs ({} {}x{} board, {} mm squares)\n", result.used.size(), pairs.size(),
             "chessboard", board.inner_cols, board.inner_rows, a.square_mm);
  for (const auto& r : result.rejected) fmt::print("  skipped {}: board not found in both views\n", r);
  fmt::print("  RMS reprojection error        {:.3f} px\n", result.rms_px);
  fmt::print("  mean epipolar error (rectified) {:.3f} px\n", result.epipolar_error_px);
  fmt::print("  left focal {:.1f} px, principal point ({:.1f}, {:.1f}); baseline {:.1f} mm\n", c.M1(0, 0), c.M1(0, 2),
             c.M1(1, 2), 1000.0 * c.T.norm());
  fmt::print("wrote {} and {} (rectified pair with horizontal lines: features should sit on them)\n", out.string(),
             preview.string());
}

}  // namespace

void registerCalibrate(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand("calibrate", "stereo calibration from chessboard pairs (OpenCV)");
  cmd->add_option("--left", args->left_glob, "left images, a quoted glob ('calib/left*.jpg')")->required();
  cmd->add_option("--right", args->right_glob, "right images, a quoted glob, paired in sorted order")->required();
  cmd->add_option("--board", args->board, "inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square-mm", args->square_mm, "side of one printed square [mm]")->required();
  cmd->add_option("--out", args->out, "calibration file to write (.yaml or .xml, OpenCV format)")->required();
  cmd->callback([args] { runCalibrate(*args); });
}

}  // namespace stereonav::app
