#include "stereonav/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io {
namespace {

/// Writes `bytes` to a temporary beside `path` and syncs it; returns the temporary's path.
std::filesystem::path writeTemporary(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + fmt::format(".tmp{}", ::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(fmt::format("cannot write '{}': directory missing or not writable", path.string()));
  std::size_t done = 0;
  int err = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0 ? errno : ENOSPC;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0 && errno != EINVAL) err = errno;  // EINVAL: a file system without fsync
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(fmt::format("cannot write '{}': {}", path.string(), err == ENOSPC ? "disk full" : std::strerror(err)));
  }
  return tmp;
}

/// The rename itself reaches the disk with its directory.
void syncDirectory(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: some file systems refuse a directory's fsync
  ::close(fd);
}

void renameInto(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(fmt::format("cannot write '{}': rename failed", path.string()));
  }
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  renameInto(writeTemporary(path, bytes), path);
  syncDirectory(path);
}

StagedFiles::~StagedFiles() {
  std::error_code ignored;
  for (const auto& [tmp, target] : staged_) std::filesystem::remove(tmp, ignored);
}

void StagedFiles::add(const std::filesystem::path& path, std::string_view bytes) {
  staged_.emplace_back(writeTemporary(path, bytes), path);
}

void StagedFiles::commit() {
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    try {
      renameInto(staged_[i].first, staged_[i].second);
    } catch (...) {
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(i + 1));  // the rest: removed
      throw;
    }
  }
  if (!staged_.empty()) syncDirectory(staged_.back().second);
  staged_.clear();
}

void ensureDirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error(fmt::format("cannot create output directory '{}': {}", dir.string(),
                            ec ? ec.message() : "a file of that name exists"));
  }
}

}  // namespace stereonav::io
