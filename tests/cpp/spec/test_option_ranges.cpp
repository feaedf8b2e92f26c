// The planner option table (option_ranges.hpp): every numeric key of `planner:` has one
// entry, its bounds decide both the loader and check_planner_options, and its words are the
// ones both print.
#include "mvltl/spec/option_ranges.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace mvltl::spec;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string load_error(const std::string& planner) {
  try {
    parse_spec("dimension: 2\nbounds: [[0, 10], [0, 10]]\nstart: [1, 1]\ntask: F a\n"
               "regions: {a: {type: sphere, center: [5, 5], radius: 1}}\nplanner: " + planner + "\n",
               "o.yaml");
  } catch (const SpecError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("planner_option_ranges: one entry per numeric key, each readable from the options", "[spec][options]") {
  const PlannerOptions defaults;
  for (const char* key : {"step", "iterations", "beta", "time_limit", "goal_bias", "rewire_factor", "suffix_weight",
                          "bound_resolution", "bound_iterations", "suffix_trees", "prefix_time_share",
                          "refine_goal_bias", "max_automaton_states"}) {
    INFO(key);
    const OptionRange& r = planner_option_range(key);
    CHECK(r.key == key);
    CHECK_FALSE(r.what.empty());
    if (const auto v = r.value(defaults)) CHECK(within(r, *v));  // every default is in range
  }
  CHECK_THROWS_AS(planner_option_range("seed"), std::out_of_range);
  CHECK_THROWS_AS(planner_option_range("relax"), std::out_of_range);
}

TEST_CASE("within: the bounds, NaN never, +inf only for beta", "[spec][options]") {
  const OptionRange& beta = planner_option_range("beta");
  CHECK(within(beta, kInf));
  CHECK(within(beta, 1e-12));
  CHECK_FALSE(within(beta, 0.0));
  CHECK_FALSE(within(beta, -kInf));
  CHECK_FALSE(within(beta, std::nan("")));
  CHECK_FALSE(within(beta, 2e9));
  const OptionRange& time_limit = planner_option_range("time_limit");
  CHECK_FALSE(within(time_limit, kInf));
  const OptionRange& goal_bias = planner_option_range("goal_bias");
  CHECK(within(goal_bias, 0.0));
  CHECK(within(goal_bias, 1.0));
  CHECK_FALSE(within(goal_bias, 1.0000001));
}

TEST_CASE("range_text and value_text", "[spec][options]") {
  CHECK(range_text(planner_option_range("step")) == "positive and at most 1e+09");
  CHECK(range_text(planner_option_range("suffix_weight")) == ">= 0 and at most 1e+09");
  CHECK(range_text(planner_option_range("goal_bias")) == "in [0, 1]");
  CHECK(range_text(planner_option_range("iterations")) == "in [1, 1000000000]");
  CHECK(range_text(planner_option_range("beta")) == "positive and at most 1e+09 (inf or null: lexicographic)");
  CHECK(range_text(planner_option_range("max_automaton_states")) == "in [0, 2147483647] (0: no limit)");
  CHECK(value_text(planner_option_range("iterations"), 1e10) == "10000000000");
  CHECK(value_text(planner_option_range("beta"), -kInf) == "-inf");
}

TEST_CASE("the loader and check_planner_options word a range alike", "[spec][options]") {
  CHECK(load_error("{suffix_trees: 65}") == "o.yaml: planner.suffix_trees: must be in [1, 64], got 65 (line 6, column 25)");
  CHECK(load_error("{beta: -2}").find("planner.beta: must be positive and at most 1e+09 (inf or null: lexicographic), "
                                      "got -2") != std::string::npos);
  CHECK(load_error("{beta: .inf}") == "no error");
  Spec s = parse_spec("dimension: 2\nbounds: [[0, 10], [0, 10]]\nstart: [1, 1]\ntask: F a\n"
                      "regions: {a: {type: sphere, center: [5, 5], radius: 1}}\n", "o.yaml");
  s.planner.beta = -2.0;
  try {
    check_planner_options(s);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()) ==
          "planner option beta must be positive and at most 1e+09 (inf or null: lexicographic), got -2");
  }
}
