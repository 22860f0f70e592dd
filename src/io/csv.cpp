#include "stereonav/io/csv.hpp"

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"

namespace stereonav::io {

std::string csvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + '"';
}

CsvWriter::CsvWriter(std::vector<std::string> columns) : columns_(columns.size()) {
  text_ = fmt::format("{}\n", fmt::join(columns, ","));
}

void CsvWriter::addRow(const std::vector<std::optional<double>>& values) {
  STEREONAV_CHECK(values.size() == columns_, "a CSV row needs one value per column");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) text_ += ',';
    if (values[i]) text_ += fmt::format("{:.6g}", *values[i]);
  }
  text_ += '\n';
  ++rows_;
}

void CsvWriter::save(const std::filesystem::path& path) const { writeFileAtomically(path, text_); }

}  // namespace stereonav::io
