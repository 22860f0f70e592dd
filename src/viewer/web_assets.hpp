#pragma once
// The page's files, compiled into the binary from web/ (cmake/EmbedFiles.cmake): the only files the
// viewer serves.
#include <span>

#include "stereonav/core/embedded_text.hpp"

namespace stereonav::viewer {

std::span<const EmbeddedText> webAssets();

}  // namespace stereonav::viewer
