#pragma once
// The reports' JSON is written with fmt; free text in it (world names from files, reasons, paths)
// goes through jsonString so that a quote or a backslash cannot break the file.
#include <string>
#include <string_view>

namespace stereonav::io {

/// `text` as a JSON string literal, quotes included (RFC 8259 escapes; control characters as \u00XX).
std::string jsonString(std::string_view text);
/// jsonString(text), or null for an empty text (an option not given).
std::string jsonStringOrNull(std::string_view text);

}  // namespace stereonav::io
