#pragma once
// No half-written outputs: everything stereonav writes goes to a temporary file beside the target,
// is flushed to the disk (fsync), and is renamed over the target only when complete; the directory
// is synced after the rename. A kill or a power cut leaves the old file or the new one, never a torn
// one (tests/apps/kill_test.cpp kills runs at random moments and reads what is left).
#include <filesystem>
#include <string_view>
#include <utility>
#include <vector>

namespace stereonav::io {

/// Writes bytes to path atomically (temp file + fsync + rename). Throws stereonav::Error naming the path.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// Files replaced together (a report's parts): each is written complete beside its target first;
/// commit() renames them into place in the order added, so the one that describes the others goes
/// last. Before commit() a kill leaves every old file as it was; a set never committed removes its
/// temporaries when destroyed.
class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles();
  /// Writes the temporary now (throws Error naming `path` when it cannot).
  void add(const std::filesystem::path& path, std::string_view bytes);
  void commit();

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  ///< temporary, target
};

/// Creates an output directory (and parents); throws stereonav::Error when it cannot.
void ensureDirectory(const std::filesystem::path& dir);

}  // namespace stereonav::io
