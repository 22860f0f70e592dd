#pragma once
// Helpers for Options::validate(): the message names the field, its value and the rule broken
// (STYLE.md, after Ceres' OPTION_GE). Throws stereonav::Error on the first violation.
#include <cmath>
#include <string_view>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav {

template <typename T>
void requireThat(bool ok, std::string_view field, const T& value, std::string_view rule) {
  if (!ok) throw Error(fmt::format("{} = {}: must be {}", field, value, rule));
}

template <typename T>
void requireInRange(std::string_view field, T value, T lo, T hi) {
  requireThat(value >= lo && value <= hi, field, value, fmt::format("in [{}, {}]", lo, hi));
}

inline void requireFinite(std::string_view field, double value) {
  requireThat(std::isfinite(value), field, value, "a finite number");
}

}  // namespace stereonav
