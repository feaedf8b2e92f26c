#pragma once
/// \file option_ranges.hpp
/// The documented range of every numeric planner option (docs/spec_format.md, `planner:`
/// table), in one table. The spec loader, check_planner_options and planning::solve's
/// overrides all check against it, so their messages give the same range.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mvltl/spec/spec.hpp"

namespace mvltl::spec {

/// One numeric planner option: its key, its range and what it is.
struct OptionRange {
  std::string_view key;   ///< the snake_case key of C++, YAML and Python: "beta"
  std::string_view what;  ///< what the value is: "a number of seconds"
  double min = 0.0;
  double max = 0.0;
  bool min_open = false;      ///< (min, max] instead of [min, max]
  bool integer = false;       ///< an integer option (messages print it without a fraction)
  bool inf_allowed = false;   ///< +inf is a value too (beta: lexicographic)
  std::string_view note;      ///< what special values mean, may be empty ("0: no limit")
  /// The option's value in `o`; nothing when it is unset (an absent optional, beta = inf).
  std::optional<double> (*value)(const PlannerOptions& o) = nullptr;
};

/// Every numeric planner option. Not seed: its type (unsigned 64 bits) is its range.
const std::vector<OptionRange>& planner_option_ranges();

/// The entry of `key`; throws std::out_of_range for a key without one.
const OptionRange& planner_option_range(std::string_view key);

/// Whether `v` is in `r`: NaN never is, +inf only where r.inf_allowed.
bool within(const OptionRange& r, double v);

/// The range in words, for "must be ...": "positive and at most 1e+09", "in [0, 1]",
/// "in [1, 1000000000]", with the note in brackets.
std::string range_text(const OptionRange& r);

/// `v` as messages print a value of `r` (integers without a fraction or exponent).
std::string value_text(const OptionRange& r, double v);

}  // namespace mvltl::spec
