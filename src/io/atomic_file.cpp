#include "stereonav/io/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io {

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + fmt::format(".tmp{}", ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(fmt::format("cannot write '{}': directory missing or not writable", path.string()));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw Error(fmt::format("cannot write '{}': write failed (disk full?)", path.string()));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error(fmt::format("cannot write '{}': rename failed", path.string()));
  }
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
