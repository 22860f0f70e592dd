#include "stereonav/io/text_file.hpp"

#include <fstream>
#include <iterator>
#include <system_error>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io {

std::string readTextFileBounded(const std::filesystem::path& path, std::uintmax_t max_bytes, std::string_view what,
                                std::string_view missing_hint) {
  const std::string name = what.empty() ? fmt::format("'{}'", path.string()) : fmt::format("{} '{}'", what, path.string());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(fmt::format("{}: no such file{}{}", name, missing_hint.empty() ? "" : "; ", missing_hint));
  }
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (ec || bytes > max_bytes) {
    const std::string limit = max_bytes % (1u << 20) == 0 ? fmt::format("{} MB", max_bytes >> 20) : fmt::format("{} bytes", max_bytes);
    throw Error(fmt::format("{}: {} bytes; such a file is at most {}", name, ec ? 0 : bytes, limit));
  }
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw Error(fmt::format("{}: cannot be read", name));
  return text;
}

}  // namespace stereonav::io
