#pragma once
// No half-written outputs: everything stereonav writes goes to a temporary file beside the
// target and is renamed over it only when complete.
#include <filesystem>
#include <string_view>

namespace stereonav::io {

/// Writes bytes to path atomically (temp file + rename). Throws stereonav::Error naming the path.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// Creates an output directory (and parents); throws stereonav::Error when it cannot.
void ensureDirectory(const std::filesystem::path& dir);

}  // namespace stereonav::io
