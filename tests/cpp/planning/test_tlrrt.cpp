// TL-RRT* on large automata (issue 16, item 5): the planner's size budget
// (PlannerOptions::max_automaton_states) stops before any tree with PlannerLimit naming the
// limit and the size; below it, a plan on a few thousand states runs its iterations with
// trees whose memory follows the states reached, not |Q|^2 per position. Same seed, same plan.
#include "mvltl/planning/tlrrt.hpp"

#include <catch2/catch.hpp>

#include <string>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/spec/spec.hpp"

using mvltl::automata::Buchi;
using mvltl::automata::Guard;
using namespace mvltl::planning;

namespace {

const char* kSpec = R"(
dimension: 2
bounds: [[0, 1], [0, 1]]
robot: {radius: 0.0}
start: [0.35, 0.35]
obstacles:
  - {type: box, min: [0.3, 0.0], max: [0.7, 0.2]}
  - {type: box, min: [0.2, 0.53], max: [0.9, 0.62]}
regions:
  l1: {type: box, min: [0.1, 0.7], max: [0.3, 0.9]}
  l2: {type: box, min: [0.7, 0.7], max: [0.9, 0.9]}
  l3: {type: box, min: [0.7, 0.3], max: [0.9, 0.5]}
task: "G !o & F l1"
planner: {iterations: 100, seed: 3}
)";

// n states over l1, l2, l3, o: a ring whose step q -> q+1 needs l(q mod 3), a jump
// q -> 3q+1, self-loops on !o; every 10th state accepting (state-based).
Buchi ring(int n) {
  Buchi a({"l1", "l2", "l3", "o"}, n, 0);
  for (int q = 0; q < n; ++q) {
    const bool acc = q % 10 == 9;
    a.add_edge(q, q, Guard::literal(3, false), acc);
    a.add_edge(q, (q + 1) % n, Guard::literal(q % 3, true) & Guard::literal(3, false), acc);
    a.add_edge(q, (3 * q + 1) % n, Guard::literal((q + 1) % 3, true) & Guard::literal(3, false), acc);
  }
  return a;
}

}  // namespace

TEST_CASE("plan_tlrrt: max_automaton_states stops before any tree", "[tlrrt][limits]") {
  const mvltl::spec::Spec spec = mvltl::spec::parse_spec(kSpec, "ring.yaml");
  CHECK(spec.planner.max_automaton_states == 20000);
  mvltl::spec::PlannerOptions o = spec.planner;
  o.max_automaton_states = 100;
  try {
    plan_tlrrt(spec, ring(300), o);
    FAIL("no PlannerLimit");
  } catch (const PlannerLimit& e) {
    CHECK(e.limit() == "max_automaton_states");
    CHECK(e.size() == 300);
    CHECK(e.bound() == 100);
    const std::string m = e.what();
    CHECK(m.find("300 states") != std::string::npos);
    CHECK(m.find("max_automaton_states = 100") != std::string::npos);
  }
  // An input error like the others: an std::invalid_argument.
  CHECK_THROWS_AS(plan_tlrrt(spec, ring(300), o), std::invalid_argument);
  o.max_automaton_states = 300;
  CHECK_NOTHROW(plan_tlrrt(spec, ring(300), o));
  o.max_automaton_states = 0;  // no limit
  CHECK_NOTHROW(plan_tlrrt(spec, ring(300), o));
}

TEST_CASE("plan_tlrrt: a 5,000-state automaton plans, deterministically", "[tlrrt][limits]") {
  const mvltl::spec::Spec spec = mvltl::spec::parse_spec(kSpec, "ring.yaml");
  mvltl::spec::PlannerOptions o = spec.planner;
  o.iterations = 150;
  o.certify = false;
  const Buchi a = ring(5000);
  // Before issue 16 each position held a 5,000 x 5,000 table (25 MB): a few hundred
  // positions were gigabytes. Now this runs in well under a second and a few MB.
  const Plan p1 = plan_tlrrt(spec, a, o);
  const Plan p2 = plan_tlrrt(spec, a, o);
  CHECK(p1.stats.prefix_iterations >= 150);
  CHECK(p1.stats.nodes > 0);
  CHECK(p1.found == p2.found);
  CHECK(p1.stats.nodes == p2.stats.nodes);
  CHECK(p1.violation_total() == p2.violation_total());
  CHECK(p1.prefix_length == p2.prefix_length);
  REQUIRE(p1.prefix.size() == p2.prefix.size());
  for (std::size_t i = 0; i < p1.prefix.size(); ++i) {
    CHECK(p1.prefix[i].q == p2.prefix[i].q);
    CHECK(p1.prefix[i].x == p2.prefix[i].x);
  }
}
