// One planning call (request.hpp): the overrides and their checks (beta's one rule), where
// the task comes from, and PlanSetup / solve against the steps they stand for.
#include "mvltl/planning/request.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/planning/plan_json.hpp"
#include "mvltl/planning/task.hpp"
#include "mvltl/spec/spec.hpp"

using namespace mvltl::planning;
using mvltl::spec::parse_spec;
using mvltl::spec::Spec;

namespace {

const char* kSpec = R"(
dimension: 2
bounds: [[0, 1], [0, 1]]
robot: {radius: 0.0}
start: [0.35, 0.35]
obstacles:
  - {type: box, min: [0.3, 0.0], max: [0.7, 0.2]}
regions:
  l1: {type: box, min: [0.1, 0.7], max: [0.3, 0.9]}
  l2: {type: box, min: [0.7, 0.7], max: [0.9, 0.9]}
task: "G !o & F l1"
planner: {iterations: 200, seed: 3, beta: 5}
)";

constexpr double kInf = std::numeric_limits<double>::infinity();

// The message of apply_overrides on `request`, or "no error".
std::string override_error(const PlanRequest& request) {
  Spec s = parse_spec(kSpec, "r.yaml");
  try {
    apply_overrides(s, request);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

// Plan JSON without its timing keys (*_s, time_limit), which differ run to run.
nlohmann::json without_times(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  const auto strip = [](auto& self, nlohmann::json& node) -> void {
    if (node.is_object()) {
      for (auto it = node.begin(); it != node.end();) {
        const std::string& k = it.key();
        if (k.find("time") != std::string::npos || (k.size() > 2 && k.compare(k.size() - 2, 2, "_s") == 0))
          it = node.erase(it);
        else
          self(self, *it++);
      }
    } else if (node.is_array()) {
      for (auto& v : node) self(self, v);
    }
  };
  strip(strip, j);
  return j;
}

PlanRequest with_beta(double beta) {
  PlanRequest r;
  r.beta = beta;
  return r;
}

}  // namespace

TEST_CASE("apply_overrides sets each override and keeps the rest", "[request]") {
  const Spec base = parse_spec(kSpec, "r.yaml");
  Spec s = base;
  apply_overrides(s, PlanRequest{});
  CHECK(s == base);
  PlanRequest r;
  r.seed = 9, r.iterations = 50, r.time_limit = 2.5, r.relax = false, r.beta = 2.0, r.step = 0.05, r.certify = false;
  apply_overrides(s, r);
  CHECK(s.planner.seed == 9);
  CHECK(s.planner.iterations == 50);
  CHECK(s.planner.time_limit == 2.5);
  CHECK_FALSE(s.planner.relax);
  CHECK(s.planner.beta == 2.0);
  CHECK(s.planner.step == 0.05);
  CHECK_FALSE(s.planner.certify);
  CHECK(s.planner.goal_bias == base.planner.goal_bias);
}

TEST_CASE("beta: > 0 or +inf (lexicographic); -inf, 0, negative and NaN are errors naming beta", "[request]") {
  Spec s = parse_spec(kSpec, "r.yaml");
  REQUIRE(s.planner.beta == 5.0);
  apply_overrides(s, with_beta(kInf));
  CHECK_FALSE(s.planner.beta.has_value());
  for (const double bad : {-kInf, 0.0, -1.0, std::nan("")}) {
    INFO(bad);
    const std::string m = override_error(with_beta(bad));
    CHECK(m.rfind("planner option beta must be positive", 0) == 0);
    CHECK(m.find("inf or null: lexicographic") != std::string::npos);
  }
  CHECK(override_error(with_beta(1e-3)) == "no error");
}

TEST_CASE("apply_overrides checks the ranges of the option table", "[request]") {
  PlanRequest r;
  r.iterations = 0;
  CHECK(override_error(r) == "planner option iterations must be in [1, 1000000000], got 0");
  r = {};
  r.time_limit = kInf;
  CHECK(override_error(r) == "planner option time_limit must be positive and at most 1e+09, got inf");
  r = {};
  r.step = 1e-9;
  CHECK(override_error(r).find("step 1e-09 is below the limit") != std::string::npos);
}

TEST_CASE("task_source: the automaton, a formula, or the spec's task", "[request]") {
  PlanRequest r;
  CHECK(task_source(r) == "spec");
  r.task = "F l2";
  CHECK(task_source(r) == "task");
  r.task.reset();
  r.nba_hoa = "HOA: v1";
  CHECK(task_source(r) == "automaton");
}

TEST_CASE("solve plans as the steps it stands for, with the provenance", "[request]") {
  const Spec spec = parse_spec(kSpec, "r.yaml");
  PlanRequest r;
  r.task = "G !o & F l2";
  r.seed = 4;
  const Plan plan = solve(spec, r);
  REQUIRE(plan.found);
  REQUIRE(plan.provenance);
  CHECK(plan.provenance->task_from == "task");

  Spec by_hand = spec;
  by_hand.planner.seed = 4;
  const mvltl::automata::Buchi nba = task_automaton(by_hand, r.task);
  Plan expected = plan_tlrrt(by_hand, nba, by_hand.planner);
  expected.provenance = provenance_for(by_hand, "task");
  const int d = spec.workspace.dimension;
  CHECK(without_times(plan_to_json(plan, d)) == without_times(plan_to_json(expected, d)));
}

TEST_CASE("PlanSetup: the automaton of the request, its errors, and a stopped translation", "[request]") {
  const Spec spec = parse_spec(kSpec, "r.yaml");
  PlanRequest from_hoa;
  from_hoa.nba_hoa = mvltl::automata::to_hoa(mvltl::automata::translate("G !o & F l2"));
  from_hoa.iterations = 100;
  PlanSetup setup(spec, from_hoa);
  CHECK(setup.spec().planner.iterations == 100);
  const Plan plan = setup.solve();
  REQUIRE(plan.provenance);
  CHECK(plan.provenance->task_from == "automaton");

  PlanRequest both = from_hoa;
  both.task = "F l1";
  PlanSetup clash(spec, both);
  CHECK_THROWS_AS(clash.setup(), std::invalid_argument);

  PlanRequest unknown;
  unknown.task = "F zz";
  PlanSetup undefined(spec, unknown);
  CHECK_THROWS_AS(undefined.setup(), mvltl::spec::SpecError);
  CHECK(undefined.spec().task == "F zz");  // what the error's caller words it with

  PlanSetup stopped(spec, PlanRequest{});
  try {
    stopped.setup([] { return true; });
    FAIL("the translation did not stop");
  } catch (const mvltl::automata::TranslationLimit& e) {
    CHECK(e.limit() == "interrupted");
  }

  PlanRequest bad;
  bad.beta = -kInf;
  CHECK_THROWS_AS(PlanSetup(spec, bad), std::invalid_argument);
}
