// decompose(): hand-built lasso plans cut into reach-avoid segments (waypoints, chaining of
// q / q_next, goals, cost-to-go, zero-length merges, violation attribution).
#include "mvltl/planning/decompose.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

using mvltl::automata::Buchi;
using mvltl::automata::Guard;
using mvltl::planning::decompose;
using mvltl::planning::PathNode;
using mvltl::planning::Plan;
using mvltl::planning::Point;
using mvltl::planning::Segment;
using mvltl::planning::ViolationStep;

namespace {

constexpr std::uint64_t G1 = 1, G2 = 2;

Buchi automaton(int states) {
  Buchi a({"g1", "g2"}, states, 0);
  for (int q = 0; q < states; ++q)
    for (int r = 0; r < states; ++r) a.add_edge(q, r, Guard::truth(), false);
  return a;
}

PathNode node(double x, double y, int q, std::uint64_t label = 0) { return PathNode{Point(x, y, 0), q, label}; }

ViolationStep step(const char* part, int edge, int q, int q_next, int cost) {
  ViolationStep s;
  s.part = part, s.edge = edge, s.q = q, s.q_next = q_next, s.cost = cost, s.required = "g1";
  return s;
}

Plan base_plan() {
  Plan p;
  p.found = true;
  p.aps = {"g1", "g2"};
  return p;
}

std::vector<Point> pts(std::initializer_list<std::pair<double, double>> xy) {
  std::vector<Point> out;
  for (auto [x, y] : xy) out.emplace_back(x, y, 0);
  return out;
}

void check_waypoints(const Segment& s, const std::vector<Point>& expected) {
  REQUIRE(s.waypoints.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) CHECK((s.waypoints[i] - expected[i]).norm() == Approx(0.0));
}

void check_invariants(const Plan& p) {
  for (std::size_t k = 0; k < p.segments.size(); ++k) {
    const Segment& s = p.segments[k];
    CHECK(s.index == static_cast<int>(k));
    REQUIRE(s.waypoints.size() >= 2);
    REQUIRE(s.cost_to_go.size() == s.waypoints.size());
    CHECK(s.cost_to_go.back() == 0.0);
    CHECK(s.cost_to_go.front() > 0.0);
    for (std::size_t i = 1; i < s.waypoints.size(); ++i)
      CHECK(s.cost_to_go[i - 1] - s.cost_to_go[i] == Approx((s.waypoints[i] - s.waypoints[i - 1]).norm()));
    if (k + 1 < p.segments.size()) {
      CHECK(s.q_next == p.segments[k + 1].q);
      CHECK((s.waypoints.back() - p.segments[k + 1].waypoints.front()).norm() == 0.0);
    }
  }
}

}  // namespace

TEST_CASE("decompose: runs of equal q become chained segments; the suffix wraps", "[decompose]") {
  Plan p = base_plan();
  p.prefix = {node(0, 0, 0), node(1, 0, 0), node(2, 0, 0, G1), node(3, 0, 1), node(3, 1, 1, G2), node(3, 2, 2)};
  p.suffix = {node(3, 2, 2), node(4, 2, 3, G1), node(4, 3, 2), node(3, 2, 2)};
  p.violation_steps = {step("prefix", 2, 0, 1, 1), step("prefix", 3, 1, 1, 2), step("suffix", 0, 2, 3, 4),
                       step("suffix", 1, 3, 2, 8), step("suffix", 1, 2, 2, 16)};
  p.violation_prefix = 3, p.violation_suffix = 28;
  decompose(p, automaton(4));
  REQUIRE(p.segments.size() == 5);
  check_invariants(p);
  const auto& s = p.segments;

  CHECK(s[0].part == "prefix");
  CHECK(s[0].q == 0);
  CHECK(s[0].q_next == 1);
  CHECK(s[0].goal == "g1");
  CHECK(s[0].goal_label == G1);
  check_waypoints(s[0], pts({{0, 0}, {1, 0}, {2, 0}}));
  CHECK(s[0].cost_to_go == std::vector<double>{2.0, 1.0, 0.0});

  // The motion 2,0 -> 3,0 is read in q1 (the transition was taken at 2,0): it opens segment 1.
  check_waypoints(s[1], pts({{2, 0}, {3, 0}, {3, 1}}));
  CHECK(s[1].q == 1);
  CHECK(s[1].q_next == 2);
  CHECK(s[1].goal == "g2");

  // The prefix's last segment ends at the junction; its q_next is what the first suffix edge enters.
  check_waypoints(s[2], pts({{3, 1}, {3, 2}}));
  CHECK(s[2].part == "prefix");
  CHECK(s[2].q == 2);
  CHECK(s[2].q_next == 3);
  CHECK(s[2].goal.empty());

  check_waypoints(s[3], pts({{3, 2}, {4, 2}}));
  CHECK(s[3].part == "suffix");
  CHECK(s[3].q == 3);
  CHECK(s[3].q_next == 2);
  CHECK(s[3].goal == "g1");

  check_waypoints(s[4], pts({{4, 2}, {4, 3}, {3, 2}}));
  CHECK(s[4].part == "suffix");
  CHECK(s[4].q == 2);
  CHECK(s[4].q_next == s[3].q);  // the cycle closes
  CHECK(s[4].cost_to_go.front() == Approx(1.0 + std::sqrt(2.0)));

  // Transition reads go to the segment they close; self-loop reads to the segment of the motion;
  // the suffix's first read (at the junction s0 == s_last) to the last suffix segment.
  CHECK(p.violation_steps[0].segment == 0);
  CHECK(p.violation_steps[1].segment == 1);
  CHECK(p.violation_steps[2].segment == 4);
  CHECK(p.violation_steps[3].segment == 3);
  CHECK(p.violation_steps[4].segment == 4);
  CHECK(s[0].violation == 1);
  CHECK(s[1].violation == 2);
  CHECK(s[2].violation == 0);
  CHECK(s[3].violation == 8);
  CHECK(s[4].violation == 20);
  CHECK(s[0].violation + s[1].violation + s[2].violation == p.violation_prefix);
  CHECK(s[3].violation + s[4].violation == p.violation_suffix);
}

TEST_CASE("decompose: transitions taken in place are merged away", "[decompose]") {
  Plan p = base_plan();
  // q0 -> q1 at the start in place, q1 -> q2 -> q3 in place at (1, 0), q3 -> q4 in place at the end.
  p.prefix = {node(0, 0, 0), node(0, 0, 1), node(1, 0, 1, G1), node(1, 0, 2, G1),
              node(1, 0, 3, G1), node(2, 0, 3, G2), node(2, 0, 4, G2)};
  p.suffix = {node(2, 0, 4, G2)};  // trivial: stay
  p.violation_steps = {step("prefix", 0, 0, 1, 1), step("prefix", 2, 1, 2, 2), step("prefix", 3, 2, 3, 4),
                       step("prefix", 5, 3, 4, 8), step("suffix", 0, 4, 4, 16)};
  decompose(p, automaton(5));
  REQUIRE(p.segments.size() == 2);
  check_invariants(p);
  const auto& s = p.segments;
  check_waypoints(s[0], pts({{0, 0}, {1, 0}}));
  CHECK(s[0].q == 0);  // the first merged state: the chain starts at the initial state
  CHECK(s[0].q_next == 2);
  CHECK(s[0].goal == "g1");
  check_waypoints(s[1], pts({{1, 0}, {2, 0}}));
  CHECK(s[1].q == 2);
  CHECK(s[1].q_next == 4);  // the trailing in-place transition is merged into its predecessor
  CHECK(s[1].goal == "g2");
  CHECK(s[0].violation == 1 + 2);
  // The in-place q2 -> q3 (read at (1, 0), the start of segment 1) and the closing q3 -> q4;
  // the trivial suffix's stay read goes to the last prefix segment.
  CHECK(s[1].violation == 4 + 8 + 16);
  for (const auto& st : p.violation_steps) CHECK(st.segment >= 0);
}

TEST_CASE("decompose: the goal names every AP of the destination's label", "[decompose]") {
  Plan p = base_plan();
  p.prefix = {node(0, 0, 0), node(1, 1, 0, G1 | G2), node(2, 1, 1)};
  p.suffix = {node(2, 1, 1), node(2, 2, 1), node(2, 1, 1)};
  decompose(p, automaton(2));
  REQUIRE(p.segments.size() == 3);
  check_invariants(p);
  CHECK(p.segments[0].goal == "g1 & g2");
  CHECK(p.segments[1].q == 1);
  CHECK(p.segments[1].q_next == 1);  // the prefix/suffix cut is not a state change here
  CHECK(p.segments[2].part == "suffix");
  CHECK(p.segments[2].q == 1);
  CHECK(p.segments[2].q_next == 1);
  check_waypoints(p.segments[2], pts({{2, 1}, {2, 2}, {2, 1}}));
}

TEST_CASE("decompose: degenerate parts", "[decompose]") {
  SECTION("no plan: no segments") {
    Plan p = base_plan();
    p.found = false;
    decompose(p, automaton(2));
    CHECK(p.segments.empty());
  }
  SECTION("the start is the junction: suffix segments only") {
    Plan p = base_plan();
    p.prefix = {node(0, 0, 1)};
    p.suffix = {node(0, 0, 1), node(1, 0, 0, G1), node(0, 0, 1)};
    p.violation_steps = {step("suffix", 0, 1, 0, 1)};
    decompose(p, automaton(2));
    REQUIRE(p.segments.size() == 2);
    check_invariants(p);
    CHECK(p.segments[0].part == "suffix");
    CHECK(p.segments[0].index == 0);
    CHECK(p.segments[1].q_next == p.segments[0].q);
    CHECK(p.violation_steps[0].segment == 1);
  }
  SECTION("a suffix cycle of zero length gives no suffix segment") {
    Plan p = base_plan();
    p.prefix = {node(0, 0, 0), node(1, 0, 1, G1)};
    p.suffix = {node(1, 0, 1, G1), node(1, 0, 0, G1), node(1, 0, 1, G1)};
    p.violation_steps = {step("suffix", 1, 0, 1, 3)};
    decompose(p, automaton(2));
    REQUIRE(p.segments.size() == 1);
    CHECK(p.segments[0].part == "prefix");
    CHECK(p.violation_steps[0].segment == 0);
    CHECK(p.segments[0].violation == 3);
  }
  SECTION("states outside the automaton are an error") {
    Plan p = base_plan();
    p.prefix = {node(0, 0, 0), node(1, 0, 7)};
    p.suffix = {node(1, 0, 7)};
    CHECK_THROWS_AS(decompose(p, automaton(2)), std::invalid_argument);
  }
}

namespace {

// A segment of `part` from (x0, 0) to (x1, 0) with goal label `label`.
Segment hand_segment(int index, const char* part, double x0, double x1, std::uint64_t label) {
  Segment s;
  s.index = index, s.part = part, s.goal_label = label;
  s.waypoints = pts({{x0, 0.0}, {x1, 0.0}});
  s.cost_to_go = {x1 - x0, 0.0};
  return s;
}

}  // namespace

TEST_CASE("is_hop: a short segment after one of the same goal label, in the same part", "[decompose][hop]") {
  using mvltl::planning::is_hop;
  using mvltl::planning::kHopLength;
  Plan p = base_plan();
  p.segments = {hand_segment(0, "prefix", 0.0, 0.01, G1),           // the plan's first: never a hop
                hand_segment(1, "prefix", 0.01, 2.0, G1),
                hand_segment(2, "prefix", 2.0, 2.0 + kHopLength, G1),  // a hop (at most kHopLength)
                hand_segment(3, "prefix", 2.05, 2.06, G1 | G2),      // another goal label
                hand_segment(4, "suffix", 2.06, 2.07, G1 | G2),      // the suffix's first
                hand_segment(5, "suffix", 2.07, 2.2, G1 | G2)};      // too long
  CHECK_FALSE(is_hop(p, 0));
  CHECK_FALSE(is_hop(p, 1));
  CHECK(is_hop(p, 2));
  CHECK_FALSE(is_hop(p, 3));
  CHECK_FALSE(is_hop(p, 4));
  CHECK_FALSE(is_hop(p, 5));
  CHECK_FALSE(is_hop(p, 6));  // out of range
}

TEST_CASE("is_hop on facts: goal labels compare as sets of APs", "[decompose][hop]") {
  using mvltl::planning::HopFacts;
  using mvltl::planning::is_hop;
  const HopFacts before{"prefix", 1.0, {"g1", "g2"}};
  CHECK(is_hop(HopFacts{"prefix", 0.0, {"g2", "g1"}}, &before));
  CHECK_FALSE(is_hop(HopFacts{"prefix", 0.0, {"g2"}}, &before));
  CHECK_FALSE(is_hop(HopFacts{"suffix", 0.0, {"g1", "g2"}}, &before));
  CHECK_FALSE(is_hop(HopFacts{"prefix", 0.0, {"g1", "g2"}}, nullptr));
}
