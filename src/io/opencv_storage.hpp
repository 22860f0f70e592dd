#pragma once
// OpenCV YAML/XML files (calibrations, frame.yaml) opened with the checks cv::FileStorage lacks: a
// size bound before it reads the file; text only (OpenCV 4.6's XML parser dereferences a null pointer
// on a NUL byte in the header) with its line ends made newlines (its YAML parser loops forever on a
// run of carriage returns), both found by fuzz_calibration; and every exception its parsers throw
// (cv::Exception, std::length_error, ...) turned into one Error naming the file.
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <opencv2/core/persistence.hpp>

#include "stereonav/core/error.hpp"

namespace stereonav::io::detail {

/// Opens `path` for reading; `what` names the file's role in messages ("calibration", "frame file").
cv::FileStorage openTextStorage(const std::filesystem::path& path, const char* what);

/// Runs `parse`, its OpenCV exceptions (any but stereonav::Error) becoming one Error naming the file.
template <typename F>
auto guardStorage(const std::filesystem::path& path, const char* what, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(fmt::format("cannot parse {} '{}': not an OpenCV YAML/XML file ({})", what, path.string(), e.what()));
  }
}

}  // namespace stereonav::io::detail
