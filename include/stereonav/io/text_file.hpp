#pragma once
// Reading a whole text file whose size the user decides: it is refused before a byte is read when
// it is larger than the reader ever needs, so bad input never decides how much memory is allocated.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace stereonav::io {

/// The whole file at `path`. Throws Error, one line: "WHAT 'PATH': no such file[; HINT]" (also for
/// a directory), "WHAT 'PATH': N bytes; such a file is at most M MB", "WHAT 'PATH': cannot be read".
/// An empty `what` leaves the prefix out.
std::string readTextFileBounded(const std::filesystem::path& path, std::uintmax_t max_bytes, std::string_view what,
                                std::string_view missing_hint = {});

}  // namespace stereonav::io
