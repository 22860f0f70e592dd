#pragma once
// Checked reading of YAML files (worlds, robot configs): every problem is one Error naming the file,
// the line and the key, e.g. "config 'robot.yaml' line 4: complex.gate_deg: 400 is outside [0.1, 180]".
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace stereonav::io {

class YamlReader {
 public:
  /// `kind` names the file's role in messages ("world", "config"); `source` is its path or name.
  YamlReader(std::string kind, std::string source) : kind_(std::move(kind)), source_(std::move(source)) {}

  /// Parses `text`; a syntax error is an Error with the line.
  YAML::Node load(std::string_view text) const;

  [[noreturn]] void fail(const YAML::Node& node, std::string_view key, std::string_view message) const;

  /// Fails on any key of `map` not in `keys` (a misspelt key is an error, not silently a default).
  void allowKeys(const YAML::Node& map, std::string_view context, std::initializer_list<std::string_view> keys) const {
    allowKeys(map, context, std::span<const std::string_view>(keys.begin(), keys.size()));
  }
  void allowKeys(const YAML::Node& map, std::string_view context, std::span<const std::string_view> keys) const;
  YAML::Node required(const YAML::Node& map, std::string_view context, const char* key) const;

  double number(const YAML::Node& n, std::string_view key) const;
  /// A number from map[key] (or `fallback` when absent; absent and no fallback: an error), in [lo, hi].
  double number(const YAML::Node& map, std::string_view context, const char* key, std::optional<double> fallback,
                double lo = -1e9, double hi = 1e9) const;
  /// As number(), and > 0.
  double positive(const YAML::Node& map, std::string_view context, const char* key, std::optional<double> fallback,
                  double hi = 1e3) const;
  bool boolean(const YAML::Node& map, std::string_view context, const char* key, bool fallback) const;
  std::string text(const YAML::Node& map, std::string_view context, const char* key, std::string fallback) const;
  Eigen::VectorXd vector(const YAML::Node& map, std::string_view context, const char* key, int size) const;

  /// Runs `parse`, turning any yaml-cpp exception it lets through (a value of the wrong shape where
  /// no check above looked) into an Error with the line: every reader's last guard.
  template <typename F>
  auto guard(F&& parse) const -> decltype(parse()) {
    try {
      return parse();
    } catch (const YAML::Exception& e) {
      failYaml(e);
    }
  }

 private:
  [[noreturn]] void failYaml(const YAML::Exception& e) const;
  std::string kind_, source_;
};

}  // namespace stereonav::io
