#pragma once
// CSV tables: a header line, then rows of numbers (empty cells where a value is absent); saved atomically.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace stereonav::io {

/// A text cell as RFC 4180 says: in quotes, its quotes doubled, when it holds a comma, a quote or a
/// line break; as it is otherwise.
std::string csvField(std::string_view text);

class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> columns);
  /// One row; values.size() must equal the number of columns. nullopt writes an empty cell.
  void addRow(const std::vector<std::optional<double>>& values);
  std::size_t rows() const { return rows_; }
  void save(const std::filesystem::path& path) const;

 private:
  std::size_t columns_;
  std::size_t rows_ = 0;
  std::string text_;
};

}  // namespace stereonav::io
