// plan_to_json(): the schema of DESIGN.md "Plan" (key order, labels as names, trimmed
// points, nulls for a missing plan and for absent / non-finite numbers).
#include "mvltl/planning/plan_json.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <limits>

using mvltl::planning::PathNode;
using mvltl::planning::Plan;
using mvltl::planning::plan_to_json;
using mvltl::planning::Point;
using nlohmann::json;

namespace {
Plan small_plan() {
  Plan p;
  p.found = true;
  p.feasible = false;
  p.formula = "G !o & F g1";
  p.aps = {"g1", "o"};
  p.prefix = {PathNode{Point(0, 0, 9), 0, 0}, PathNode{Point(1, 0, 9), 1, 1}};
  p.suffix = {PathNode{Point(1, 0, 9), 1, 1}};
  p.violation_prefix = 1;
  mvltl::planning::ViolationStep st;
  st.part = "prefix", st.edge = 0, st.q = 0, st.q_next = 1, st.required = "g1 & !o", st.label = 2, st.cost = 2;
  st.segment = 0;
  p.violation_steps = {st};
  mvltl::planning::Segment s;
  s.index = 0, s.part = "prefix", s.q = 0, s.q_next = 1, s.goal = "g1", s.goal_label = 1;
  s.waypoints = {Point(0, 0, 9), Point(1, 0, 9)};
  s.cost_to_go = {1.0, 0.0};
  s.violation = 1;
  p.segments = {s};
  p.prefix_length = 1.0;
  p.objective = std::numeric_limits<double>::infinity();
  p.stats.iterations = 10;
  p.stats.first_solution_s = 0.5;
  p.automaton_hoa = "HOA: v1\n";
  return p;
}
}  // namespace

TEST_CASE("plan_to_json: fields, order and values", "[plan_json]") {
  const json j = json::parse(plan_to_json(small_plan(), 2));
  std::vector<std::string> keys;
  const nlohmann::ordered_json o = nlohmann::ordered_json::parse(plan_to_json(small_plan(), 2));
  for (const auto& item : o.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"formula", "found", "feasible", "dimension", "aps", "violation", "certificate",
                                         "cost", "prefix", "suffix", "segments", "stats", "automaton"});
  // No certificate computed: no bound, no claim.
  CHECK(j["violation"]["lower_bound"].is_null());
  CHECK(j["violation"]["minimal"].is_null());
  CHECK(j["certificate"]["computed"] == false);
  CHECK(j["formula"] == "G !o & F g1");
  CHECK(j["violation"]["total"] == 1);
  CHECK(j["violation"]["steps"][0]["label"] == json::array({"o"}));
  CHECK(j["violation"]["steps"][0]["required"] == "g1 & !o");
  CHECK(j["violation"]["steps"][0]["segment"] == 0);
  CHECK(j["prefix"][1]["x"] == json::array({1.0, 0.0}));  // z dropped in 2D
  CHECK(j["prefix"][1]["label"] == json::array({"g1"}));
  CHECK(j["segments"][0]["waypoints"].size() == 2);
  CHECK(j["segments"][0]["goal"] == "g1");
  CHECK(j["cost"]["objective"].is_null());  // infinite
  CHECK(j["stats"]["first_solution_s"] == 0.5);
  CHECK(j["stats"]["first_solution_iteration"].is_null());
  CHECK(j["stats"]["first_feasible_s"].is_null());
  CHECK(j["automaton"]["hoa"] == "HOA: v1\n");
  const json j3 = json::parse(plan_to_json(small_plan(), 3));
  CHECK(j3["prefix"][0]["x"] == json::array({0.0, 0.0, 9.0}));
  CHECK_THROWS_AS(plan_to_json(small_plan(), 4), std::invalid_argument);
}

TEST_CASE("plan_to_json: the certificate", "[plan_json]") {
  Plan p = small_plan();
  p.certificate.computed = true;
  p.certificate.lower_bound = 1;
  p.certificate.witness = 2;
  p.certificate.cells = 10;
  json j = json::parse(plan_to_json(p, 2));
  CHECK(j["violation"]["lower_bound"] == 1);
  CHECK(j["violation"]["minimal"] == true);  // the small plan's violation is 1
  CHECK(j["certificate"]["minimal"] == true);
  CHECK(j["certificate"]["witness_violation"] == 2);
  CHECK(j["certificate"]["cells"] == 10);
  p.certificate.lower_bound = 0;
  j = json::parse(plan_to_json(p, 2));
  CHECK(j["violation"]["minimal"] == false);
  p.found = false;
  p.certificate.lower_bound.reset();  // proven: no plan exists
  j = json::parse(plan_to_json(p, 2));
  CHECK(j["certificate"]["computed"] == true);
  CHECK(j["violation"]["lower_bound"].is_null());
  CHECK(j["violation"]["minimal"].is_null());
}

TEST_CASE("plan_to_json: no plan keeps the keys with empty paths and null totals", "[plan_json]") {
  Plan p = small_plan();
  p.found = false;
  const json j = json::parse(plan_to_json(p, 2));
  CHECK(j["found"] == false);
  CHECK(j["feasible"] == false);
  CHECK(j["prefix"].empty());
  CHECK(j["suffix"].empty());
  CHECK(j["segments"].empty());
  CHECK(j["violation"]["steps"].empty());
  CHECK(j["violation"]["total"].is_null());
  CHECK(j["cost"]["prefix_length"].is_null());
  CHECK(j["stats"]["iterations"] == 10);
}

TEST_CASE("plan_to_json: the provenance block, last, only when set", "[plan_json]") {
  Plan p = small_plan();
  const mvltl::spec::Spec spec = mvltl::spec::parse_spec(
      "dimension: 2\nbounds: [[0, 4], [0, 4]]\nrobot: {radius: 0.25}\nstart: [1, 1]\n"
      "regions: {g1: {type: box, min: [3, 3], max: [4, 4]}}\ntask: G !o & F g1\n",
      "w.yaml");
  p.provenance = mvltl::planning::provenance_for(spec, "spec");
  const nlohmann::ordered_json o = nlohmann::ordered_json::parse(plan_to_json(p, 2));
  CHECK(o.items().begin().key() == "formula");
  CHECK((--o.end()).key() == "provenance");
  const auto& prov = o["provenance"];
  CHECK(prov["spec"] == "w.yaml");
  CHECK(prov["world"] == mvltl::spec::world_fingerprint(spec));
  CHECK(prov["task"] == "G !o & F g1");
  CHECK(prov["task_from"] == "spec");
  CHECK(prov["robot_radius"] == 0.25);
  CHECK_THROWS_AS(mvltl::planning::provenance_for(spec, "elsewhere"), std::invalid_argument);
  CHECK(!json::parse(plan_to_json(small_plan(), 2)).contains("provenance"));
}
