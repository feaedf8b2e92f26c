// The planner option ranges (see option_ranges.hpp).
#include "mvltl/spec/option_ranges.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mvltl::spec {

namespace {

template <class T>
std::optional<double> as_double(const std::optional<T>& v) {
  return v ? std::optional<double>(static_cast<double>(*v)) : std::nullopt;
}

std::string real_text(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// The spec-wide limit of numbers as messages write it: 1e+09, not 1000000000.
std::string limit_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::vector<OptionRange> make_ranges() {
  const double big = kMaxMagnitude;
  const double most_iterations = static_cast<double>(kMaxIterations);
  const double most_states = static_cast<double>(std::numeric_limits<int>::max());
  using O = const PlannerOptions&;
  return {
      {"step", "a steering step (workspace units)", 0, big, true, false, false, "",
       [](O o) { return o.step; }},
      {"iterations", "an iteration budget", 1, most_iterations, false, true, false, "",
       [](O o) { return std::optional<double>(static_cast<double>(o.iterations)); }},
      {"beta", "a weight of the violation", 0, big, true, false, true, "inf or null: lexicographic",
       [](O o) { return o.beta; }},
      {"time_limit", "a number of seconds", 0, big, true, false, false, "",
       [](O o) { return o.time_limit; }},
      {"goal_bias", "a probability", 0, 1, false, false, false, "",
       [](O o) { return std::optional<double>(o.goal_bias); }},
      {"rewire_factor", "a factor of the near radius", 0, big, true, false, false, "",
       [](O o) { return std::optional<double>(o.rewire_factor); }},
      {"suffix_weight", "a weight of the suffix", 0, big, false, false, false, "",
       [](O o) { return std::optional<double>(o.suffix_weight); }},
      {"bound_resolution", "a cell side (workspace units)", 0, big, true, false, false, "",
       [](O o) { return o.bound_resolution; }},
      {"bound_iterations", "an iteration budget", 0, most_iterations, false, true, false, "",
       [](O o) { return as_double(o.bound_iterations); }},
      {"suffix_trees", "a number of trees", 1, 64, false, true, false, "",
       [](O o) { return std::optional<double>(o.suffix_trees); }},
      {"prefix_time_share", "a share of the time limit", 0, 1, false, false, false, "",
       [](O o) { return std::optional<double>(o.prefix_time_share); }},
      {"refine_goal_bias", "a probability", 0, 1, false, false, false, "",
       [](O o) { return std::optional<double>(o.refine_goal_bias); }},
      {"max_automaton_states", "a number of states", 0, most_states, false, true, false, "0: no limit",
       [](O o) { return std::optional<double>(o.max_automaton_states); }},
  };
}

}  // namespace

const std::vector<OptionRange>& planner_option_ranges() {
  static const std::vector<OptionRange> ranges = make_ranges();
  return ranges;
}

const OptionRange& planner_option_range(std::string_view key) {
  for (const OptionRange& r : planner_option_ranges())
    if (r.key == key) return r;
  throw std::out_of_range("no planner option range for '" + std::string(key) + "'");
}

bool within(const OptionRange& r, double v) {
  if (std::isinf(v) && v > 0) return r.inf_allowed;
  if (!std::isfinite(v)) return false;
  return (r.min_open ? v > r.min : v >= r.min) && v <= r.max;
}

std::string range_text(const OptionRange& r) {
  std::string text;
  if (!r.integer && r.min == 0 && r.max == kMaxMagnitude) {
    // The spec-wide magnitude limit: the lower bound is the news.
    text = std::string(r.min_open ? "positive" : ">= 0") + " and at most " + limit_text(r.max);
  } else {
    const auto bound = [&](double v) { return r.integer ? value_text(r, v) : real_text(v); };
    text = std::string("in ") + (r.min_open ? "(" : "[") + bound(r.min) + ", " + bound(r.max) + "]";
  }
  if (!r.note.empty()) text += " (" + std::string(r.note) + ")";
  return text;
}

std::string value_text(const OptionRange& r, double v) {
  if (!r.integer || !std::isfinite(v)) return real_text(v);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

}  // namespace mvltl::spec
