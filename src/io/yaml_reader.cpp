#include "stereonav/io/yaml_reader.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::io {

YAML::Node YamlReader::load(std::string_view text) const {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw Error(fmt::format("{} '{}' line {}: not valid YAML: {}", kind_, source_, e.mark.line + 1, e.msg));
  }
}

void YamlReader::failYaml(const YAML::Exception& e) const {
  throw Error(fmt::format("{} '{}' line {}: {}", kind_, source_, e.mark.line + 1, e.msg.empty() ? "malformed" : e.msg));
}

void YamlReader::fail(const YAML::Node& node, std::string_view key, std::string_view message) const {
  const int line = node.IsDefined() ? node.Mark().line + 1 : 0;
  throw Error(fmt::format("{} '{}' line {}: {}: {}", kind_, source_, line, key, message));
}

void YamlReader::allowKeys(const YAML::Node& map, std::string_view context, std::span<const std::string_view> keys) const {
  if (!map.IsMap()) fail(map, context, "expected a map of keys");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) fail(kv.first, context, "expected a word as each key");
    const std::string key = kv.first.Scalar();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      std::string list;
      for (std::string_view k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(kv.first, fmt::format("{}.{}", context, key), fmt::format("unknown key (expected one of: {})", list));
    }
  }
}

YAML::Node YamlReader::required(const YAML::Node& map, std::string_view context, const char* key) const {
  const YAML::Node n = map[key];
  if (!n) fail(map, fmt::format("{}.{}", context, key), "missing (required)");
  return n;
}

double YamlReader::number(const YAML::Node& n, std::string_view key) const {
  if (!n.IsScalar()) fail(n, key, "expected a number");
  double v;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(n, key, fmt::format("'{}' is not a number", n.Scalar()));
  }
  if (!std::isfinite(v)) fail(n, key, fmt::format("{} is not a finite number", n.Scalar()));
  return v;
}

double YamlReader::number(const YAML::Node& map, std::string_view context, const char* key, std::optional<double> fallback,
                          double lo, double hi) const {
  const YAML::Node n = map[key];
  const std::string where = fmt::format("{}.{}", context, key);
  if (!n) {
    if (!fallback) fail(map, where, "missing (required)");
    return *fallback;
  }
  const double v = number(n, where);
  if (v < lo || v > hi) fail(n, where, fmt::format("{} is outside [{}, {}]", v, lo, hi));
  return v;
}

double YamlReader::positive(const YAML::Node& map, std::string_view context, const char* key, std::optional<double> fallback,
                            double hi) const {
  const double v = number(map, context, key, fallback, -1e9, hi);
  if (!(v > 0)) fail(map[key] ? map[key] : map, fmt::format("{}.{}", context, key), fmt::format("{} must be > 0", v));
  return v;
}

bool YamlReader::boolean(const YAML::Node& map, std::string_view context, const char* key, bool fallback) const {
  const YAML::Node n = map[key];
  if (!n) return fallback;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    fail(n, fmt::format("{}.{}", context, key), fmt::format("'{}': write true or false", n.IsScalar() ? n.Scalar() : "?"));
  }
  return v;
}

std::string YamlReader::text(const YAML::Node& map, std::string_view context, const char* key, std::string fallback) const {
  const YAML::Node n = map[key];
  if (!n) return fallback;
  if (!n.IsScalar()) fail(n, fmt::format("{}.{}", context, key), "expected a word");
  return n.Scalar();
}

Eigen::VectorXd YamlReader::vector(const YAML::Node& map, std::string_view context, const char* key, int size) const {
  const YAML::Node n = required(map, context, key);
  const std::string where = fmt::format("{}.{}", context, key);
  if (!n.IsSequence() || static_cast<int>(n.size()) != size) fail(n, where, fmt::format("expected a list of {} numbers", size));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = number(n[i], where);
  return v;
}

}  // namespace stereonav::io
