#pragma once
// OpenCV YAML/XML files (calibrations, frame.yaml) read into one yaml-cpp tree, whichever format:
// YAML through yaml-cpp (OpenCV 4.6's own YAML parser loops for ever on inputs fuzz_calibration and
// fuzz_frame find within a minute: runs of carriage returns, a second %YAML directive, runs of '-'
// and ')'), XML through cv::FileStorage with the checks it lacks (text only: its XML parser
// dereferences a null pointer on a NUL byte or a malformed declaration), then copied into the same
// tree. A size bound comes before either reads the file, and every exception a parser throws becomes
// one Error naming the file.
#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io::detail {

/// The document's top-level map; `what` names the file's role in messages ("calibration", "frame file").
YAML::Node loadOpenCvStorage(const std::filesystem::path& path, const char* what);

/// A number (an int or a real, as OpenCV writes them), finite; `where` names it in the message.
double storageNumber(const YAML::Node& node, const std::string& where);

/// An `!!opencv-matrix` map (rows, cols, dt, data) of one channel and at most 16x16, its size
/// checked before anything is allocated; every element finite.
Eigen::MatrixXd storageMatrix(const YAML::Node& node, const std::string& where);

/// Runs `parse`, its parsers' exceptions (any but stereonav::Error) becoming one Error naming the file.
template <typename F>
auto guardStorage(const std::filesystem::path& path, const char* what, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const Error&) {
    throw;
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("cannot parse {} '{}' line {}: {}", what, path.string(), e.mark.line + 1,
                            e.msg.empty() ? "malformed" : e.msg));
  } catch (const std::exception& e) {
    throw Error(fmt::format("cannot parse {} '{}': not an OpenCV YAML/XML file ({})", what, path.string(), e.what()));
  }
}

}  // namespace stereonav::io::detail
