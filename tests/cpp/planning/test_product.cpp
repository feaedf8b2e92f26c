// The relaxed product's automaton side (product.hpp): its sparse transitions agree with the
// NBA edge by edge (guards merged, successors in first-mention order, D_V as
// automata::violation), and building it is linear in the automaton (issue 16, item 5: the
// dense |Q| x |Q| guard table it replaces needed 60 GB for 50,000 states).
#include "mvltl/planning/product.hpp"

#include <catch2/catch.hpp>

#include <random>

#include "mvltl/automata/analysis.hpp"

using mvltl::automata::Buchi;
using mvltl::automata::Guard;
using mvltl::planning::RelaxedProduct;

namespace {

// n states, all accepting (state-based): a ring over l0..l2, jumps, and self-loops on !l3.
Buchi ring(int n) {
  Buchi a({"l0", "l1", "l2", "l3"}, n, 0);
  for (int q = 0; q < n; ++q) {
    a.add_edge(q, q, Guard::literal(3, false), true);
    a.add_edge(q, (q + 1) % n, Guard::literal(q % 3, true) & Guard::literal(3, false), true);
    a.add_edge(q, (3 * q + 1) % n, Guard::literal((q + 1) % 3, true), true);
  }
  return a;
}

}  // namespace

TEST_CASE("RelaxedProduct: transitions, guards and violations match the NBA", "[product]") {
  Buchi a({"a", "b", "c"}, 4, 0);
  a.add_edge(0, 2, Guard::literal(0, true), false);
  a.add_edge(0, 1, Guard::literal(1, true), false);
  a.add_edge(0, 2, Guard::literal(2, true), false);  // merged into the first 0 -> 2
  a.add_edge(0, 0, Guard::truth(), false);
  a.add_edge(1, 3, Guard::literal(0, false), false);
  a.add_edge(3, 3, Guard::literal(1, true) & Guard::literal(2, false), true);
  a.add_edge(3, 1, Guard::truth(), true);
  REQUIRE(a.is_state_based());
  const RelaxedProduct p(a, true);
  CHECK(p.successors(0) == std::vector<int>{2, 1, 0});
  CHECK(p.successors(2).empty());
  CHECK(p.num_transitions() == 6);
  CHECK(p.first_transition(0) == 0);
  CHECK(p.first_transition(1) == 3);
  CHECK(p.first_transition(4) == 6);
  CHECK(p.self_loop(0) == 2);
  CHECK(p.self_loop(1) == -1);
  CHECK(p.self_loop(3) == p.transition(3, 3));
  CHECK(p.guard(0, 2).equivalent(Guard::literal(0, true) | Guard::literal(2, true)));
  CHECK(p.guard(2, 0).is_false());
  CHECK_FALSE(p.has_transition(1, 0));
  CHECK(p.accepting(3));
  CHECK_FALSE(p.accepting(0));
  for (int q = 0; q < 4; ++q)
    for (int t = p.first_transition(q); t < p.first_transition(q + 1); ++t) CHECK(p.transition(q, p.target(t)) == t);
  for (std::uint64_t sigma = 0; sigma < 8; ++sigma)
    for (int q = 0; q < 4; ++q)
      for (int q2 = 0; q2 < 4; ++q2) CHECK(p.violation(sigma, q, q2) == mvltl::automata::violation(a, sigma, q, q2));
  CHECK(p.crossing_violation({0, 0b001, 0b010, 0}, 3) == 1);  // 0b001 misses b, 0b010 fits b & !c
  CHECK(p.crossing_violation({0, 0b001, 0}, 1) == -1);         // no self-loop on 1
}

TEST_CASE("RelaxedProduct: a 50,000-state automaton is stored in linear space", "[product]") {
  const int n = 50000;
  const Buchi a = ring(n);
  const RelaxedProduct p(a, true);
  CHECK(p.num_transitions() == static_cast<int>(a.num_edges()));
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> state(0, n - 1);
  for (int k = 0; k < 2000; ++k) {
    const int q = state(rng), q2 = k % 2 ? state(rng) : (q + 1) % n;
    const std::uint64_t sigma = static_cast<std::uint64_t>(k) & 15;
    CHECK(p.violation(sigma, q, q2) == mvltl::automata::violation(a, sigma, q, q2));
  }
  const std::vector<bool> target = [&] { std::vector<bool> t(n, false); t[0] = true; return t; }();
  const std::vector<int> d = p.distances_to(target);
  CHECK(d[0] == 0);
  CHECK(d[n - 1] == 1);
}
