#pragma once
// What every libFuzzer harness shares: the input as a file (for readers that take a path), and the
// rule that a reader may refuse its input only with stereonav::Error (a one-line message); any other
// exception, a crash, a leak or undefined behaviour is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "stereonav/core/error.hpp"

namespace stereonav::fuzz {

/// The input written to a file of this process with the extension `ext` (".yaml", ".pfm", ...).
inline std::filesystem::path asFile(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  static const std::filesystem::path dir = [] {
    const char* shm = "/dev/shm";
    return std::filesystem::is_directory(shm) ? std::filesystem::path(shm) : std::filesystem::temp_directory_path();
  }();
  const std::filesystem::path path = dir / ("stereonav_fuzz_" + std::to_string(getpid()) + ext);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs `f`; stereonav::Error is a refusal (fine, and its message must be one line); anything else aborts.
template <typename F>
void expectParsedOrRefused(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    const std::string_view what = e.what();
    if (what.empty() || what.find('\n') != std::string_view::npos) {
      std::printf("refusal is not one line: '%s'\n", e.what());  // stdout: run.sh discards stderr
      std::fflush(stdout);
      std::abort();
    }
  } catch (const std::exception& e) {
    std::printf("not a stereonav::Error: %s\n", e.what());
    std::fflush(stdout);
    std::abort();
  }
}

}  // namespace stereonav::fuzz
