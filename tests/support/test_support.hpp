#pragma once
// Shared helpers for the tests (never installed, never in include/).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "stereonav/core/image.hpp"
#include "stereonav/core/rng.hpp"

namespace stereonav::test {

/// ../shared/data, or empty when absent (tests that need it skip visibly).
std::filesystem::path sharedDataDir();

/// Skips the calling test, with the reason, when the shared data folder is missing.
#define STEREONAV_REQUIRE_SHARED_DATA(sub)                                           \
  const std::filesystem::path data_dir = ::stereonav::test::sharedDataDir() / (sub); \
  if (!std::filesystem::exists(data_dir)) GTEST_SKIP() << "shared data not found: " << data_dir.string()

/// A uniformly random 8-bit image.
ImageU8 randomImage(int width, int height, std::uint64_t seed);

/// Expects `f` to throw stereonav::Error with `part` in its message.
void expectErrorMentioning(const std::function<void()>& f, const std::string& part);

/// A file's whole content ("" when it cannot be read).
std::string readTextFile(const std::filesystem::path& path);

/// A fresh empty directory under the test's temporary folder, removed when the process ends with
/// every test passed (kept after a failure, or with STEREONAV_KEEP_TEST_DIRS set).
std::filesystem::path freshTempDir(const std::string& name);

}  // namespace stereonav::test
