#pragma once
// A text file compiled into the binary (cmake/EmbedFiles.cmake): the built-in worlds, the viewer's page.
#include <string_view>

namespace stereonav {

struct EmbeddedText {
  std::string_view name;          ///< the file's name (without extension for worlds)
  std::string_view content_type;  ///< a MIME type, where one was asked for
  std::string_view text;
};

}  // namespace stereonav
