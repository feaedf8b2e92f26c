// Queries on automata (automata/analysis.hpp) on small hand-built automata: SCCs, lasso
// acceptance, distance to acceptance, accepting lassos, violation distance D_V (Def. 5).
#include "mvltl/automata/analysis.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/automata/translate.hpp"

using namespace mvltl::automata;

namespace {

const Guard kTrue = Guard::truth();
Guard lit(int ap, bool positive = true) { return Guard::literal(ap, positive); }

// Brute-force SCC check: q and r are in one SCC iff each reaches the other.
std::vector<std::vector<bool>> reach(const Buchi& a) {
  const auto n = static_cast<std::size_t>(a.num_states());
  std::vector<std::vector<bool>> r(n, std::vector<bool>(n, false));
  for (std::size_t q = 0; q < n; ++q) {
    r[q][q] = true;
    std::vector<State> todo{static_cast<State>(q)};
    while (!todo.empty()) {
      const State s = todo.back();
      todo.pop_back();
      for (int e : a.out(s)) {
        const auto d = static_cast<std::size_t>(a.edges()[static_cast<std::size_t>(e)].dst);
        if (!r[q][d]) { r[q][d] = true; todo.push_back(static_cast<State>(d)); }
      }
    }
  }
  return r;
}

}  // namespace

TEST_CASE("Buchi: construction and upkeep", "[automata][analysis]") {
  Buchi a({"a", "b"}, 2, 0);
  CHECK(a.num_states() == 2);
  CHECK(a.ap_index("b") == 1);
  CHECK(a.ap_index("zz") == -1);
  CHECK(a.letter({"b", "unknown"}) == 0b10);
  a.add_edge(0, 1, lit(0), false);
  a.add_edge(0, 1, lit(1), false);  // same (src, dst, acc): merged into one guard
  a.add_edge(0, 1, lit(0), true);   // accepting: a separate edge
  a.add_edge(1, 1, Guard::falsity(), true);  // false guards are dropped
  CHECK(a.num_edges() == 2);
  CHECK(a.edges()[0].guard == (lit(0) | lit(1)));
  CHECK(a.out(1).empty());
  CHECK_FALSE(a.is_state_based());
  CHECK(a.add_state() == 2);
  CHECK(a.num_states() == 3);
  CHECK_THROWS_AS(a.add_edge(0, 3, kTrue, false), std::invalid_argument);
  CHECK_THROWS_AS(a.add_edge(-1, 0, kTrue, false), std::invalid_argument);
  CHECK_THROWS_AS(Buchi({"a"}, 0, 0), std::invalid_argument);
  CHECK_THROWS_AS(Buchi({"a"}, 2, 2), std::invalid_argument);
  std::vector<std::string> many;
  for (int i = 0; i < 65; ++i) many.push_back("p" + std::to_string(i));
  CHECK_THROWS_AS(Buchi(many, 1, 0), std::invalid_argument);
}

TEST_CASE("strongly connected components", "[automata][analysis]") {
  // 0 -> 1 <-> 2 -> 3 (self-loop), 4 unreachable -> 0; 5 isolated.
  Buchi a({"a"}, 6, 0);
  a.add_edge(0, 1, kTrue, false);
  a.add_edge(1, 2, kTrue, false);
  a.add_edge(2, 1, kTrue, false);
  a.add_edge(2, 3, kTrue, false);
  a.add_edge(3, 3, kTrue, true);
  a.add_edge(4, 0, kTrue, false);
  const Sccs s = strongly_connected_components(a);
  REQUIRE(s.comp.size() == 6);
  CHECK(s.count == 5);
  CHECK(s.comp[1] == s.comp[2]);
  std::set<int> distinct(s.comp.begin(), s.comp.end());
  CHECK(distinct.size() == 5u);
  for (int c : s.comp) CHECK((c >= 0 && c < s.count));
  // Reverse topological order: an edge never goes to a higher-numbered component.
  for (const Edge& e : a.edges()) CHECK(s.comp[static_cast<std::size_t>(e.dst)] <= s.comp[static_cast<std::size_t>(e.src)]);
  CHECK(s.comp[3] < s.comp[1]);
  CHECK(s.comp[1] < s.comp[0]);

  // Against brute-force reachability on translated automata.
  for (const char* f : {"G!o & GF g1 & GF g2", "(p U q) U r", "G(p -> F q) & F G r", "G!o & F g1 & F g2 & F g3"}) {
    INFO(f);
    const Buchi b = translate(f);
    const Sccs t = strongly_connected_components(b);
    const auto r = reach(b);
    for (State p = 0; p < b.num_states(); ++p)
      for (State q = 0; q < b.num_states(); ++q) {
        const bool same = t.comp[static_cast<std::size_t>(p)] == t.comp[static_cast<std::size_t>(q)];
        CHECK(same == (r[static_cast<std::size_t>(p)][static_cast<std::size_t>(q)] && r[static_cast<std::size_t>(q)][static_cast<std::size_t>(p)]));
      }
    for (const Edge& e : b.edges()) CHECK(t.comp[static_cast<std::size_t>(e.dst)] <= t.comp[static_cast<std::size_t>(e.src)]);
  }
}

TEST_CASE("accepts_lasso on hand-built automata", "[automata][analysis]") {
  // GF a, transition-based: one state, accepting on a.
  Buchi gfa({"a"}, 1, 0);
  gfa.add_edge(0, 0, lit(0), true);
  gfa.add_edge(0, 0, lit(0, false), false);
  CHECK(accepts_lasso(gfa, {}, {1}));
  CHECK(accepts_lasso(gfa, {0, 0, 0}, {0, 0, 1}));
  CHECK_FALSE(accepts_lasso(gfa, {1, 1, 1}, {0}));
  // An accepting edge taken once (not on a cycle of the run) does not count.
  Buchi once({"a"}, 2, 0);
  once.add_edge(0, 1, lit(0), true);
  once.add_edge(1, 1, kTrue, false);
  CHECK_FALSE(accepts_lasso(once, {1}, {1}));
  // Blocked runs reject; nondeterminism: one accepting run is enough.
  Buchi nd({"a"}, 3, 0);
  nd.add_edge(0, 1, kTrue, false);
  nd.add_edge(0, 2, kTrue, false);
  nd.add_edge(1, 1, lit(0, false), false);
  nd.add_edge(2, 2, lit(0), true);
  CHECK(accepts_lasso(nd, {0}, {1}));
  CHECK_FALSE(accepts_lasso(nd, {0}, {0}));  // only the non-accepting branch survives
  CHECK_FALSE(accepts_lasso(nd, {0}, {0, 1}));  // both branches die
  // The cycle's wrap-around position matters: a accepting only at odd positions of the cycle.
  Buchi alt({"a"}, 2, 0);
  alt.add_edge(0, 1, kTrue, false);
  alt.add_edge(1, 0, lit(0), true);
  CHECK(accepts_lasso(alt, {}, {0, 1}));
  CHECK_FALSE(accepts_lasso(alt, {}, {1, 0}));
  CHECK(accepts_lasso(alt, {1}, {1, 0}));
  CHECK_THROWS_AS(accepts_lasso(gfa, {1}, {}), std::invalid_argument);
}

TEST_CASE("distance_to_acceptance and has_accepting_lasso", "[automata][analysis]") {
  // 0 -a-> 1 -b-> 2 (accepting self-loop); 0 -!a-> 3 (dead: non-accepting loop);
  // 4 -> 5 with an accepting edge 4 -> 5 that lies on no cycle; 5 loops non-accepting.
  Buchi a({"a", "b"}, 6, 0);
  a.add_edge(0, 1, lit(0), false);
  a.add_edge(1, 2, lit(1), false);
  a.add_edge(1, 1, lit(1, false), false);
  a.add_edge(2, 2, kTrue, true);
  a.add_edge(0, 3, lit(0, false), false);
  a.add_edge(3, 3, kTrue, false);
  a.add_edge(4, 5, kTrue, true);
  a.add_edge(5, 5, kTrue, false);
  CHECK(distance_to_acceptance(a) == std::vector<int>{2, 1, 0, -1, -1, -1});
  CHECK(has_accepting_lasso(a) == std::vector<bool>{true, true, true, false, false, false});

  // An accepting edge inside a larger cycle: its source is at 0, the others count the steps.
  Buchi ring({"a"}, 4, 0);
  ring.add_edge(0, 1, kTrue, false);
  ring.add_edge(1, 2, kTrue, false);
  ring.add_edge(2, 3, kTrue, true);
  ring.add_edge(3, 0, kTrue, false);
  CHECK(distance_to_acceptance(ring) == std::vector<int>{2, 1, 0, 3});

  // Translated automata: 0 exactly at sources of accepting cycle edges; every state of a
  // reduced automaton with a non-empty language has an accepting lasso.
  for (const char* f : {"G!o & F(g1 & F(g2 & F g3))", "GF a -> GF b", "a U (b & X G c)"}) {
    INFO(f);
    const Buchi b = translate(f);
    const auto d = distance_to_acceptance(b);
    const Sccs s = strongly_connected_components(b);
    for (State q = 0; q < b.num_states(); ++q) {
      bool source = false;
      for (int e : b.out(q)) {
        const Edge& ed = b.edges()[static_cast<std::size_t>(e)];
        source = source || (ed.accepting && s.comp[static_cast<std::size_t>(ed.dst)] == s.comp[static_cast<std::size_t>(q)]);
      }
      CHECK((d[static_cast<std::size_t>(q)] == 0) == source);
      CHECK(d[static_cast<std::size_t>(q)] >= 0);
      // Bellman: d(q) = 1 + min over successors, unless q is a source.
      if (!source) {
        int best = -1;
        for (int e : b.out(q)) {
          const int dd = d[static_cast<std::size_t>(b.edges()[static_cast<std::size_t>(e)].dst)];
          if (dd >= 0 && (best < 0 || dd < best)) best = dd;
        }
        CHECK(d[static_cast<std::size_t>(q)] == best + 1);
      }
    }
  }
  // e-3: one letter may hold g1, g2 and g3 at once, so the start is one step from acceptance;
  // the states waiting for g2 or g3 are too, and the accepting loop is at 0.
  const auto e3 = distance_to_acceptance(translate("G!o & F(g1 & F(g2 & F g3))"));
  CHECK(e3.size() == 4);
  CHECK(std::count(e3.begin(), e3.end(), 0) == 1);
  CHECK(std::count(e3.begin(), e3.end(), 1) == 3);
}

TEST_CASE("violation: D_V of a transition (Def. 5)", "[automata][analysis]") {
  // aps: o, g1, g2. 0 -(g1 & !o)-> 1, 0 -(g2 & !o | g1 & g2)-> 1, 0 -!o-> 0.
  Buchi a({"o", "g1", "g2"}, 2, 0);
  const Guard o = lit(0), g1 = lit(1), g2 = lit(2);
  a.add_edge(0, 1, g1 & !o, false);
  a.add_edge(0, 1, (g2 & !o) | (g1 & g2), true);
  a.add_edge(0, 0, !o, false);
  a.add_edge(1, 1, kTrue, true);
  CHECK(violation(a, a.letter({"g1"}), 0, 1) == 0);
  CHECK(violation(a, a.letter({}), 0, 1) == 1);            // add g1 (or g2)
  CHECK(violation(a, a.letter({"o"}), 0, 1) == 2);         // drop o and add g1, or add g1 and g2
  CHECK(violation(a, a.letter({"o", "g1"}), 0, 1) == 1);   // drop o, or add g2
  CHECK(violation(a, a.letter({"o", "g1", "g2"}), 0, 1) == 0);
  CHECK(violation(a, a.letter({"o"}), 0, 0) == 1);
  CHECK(violation(a, a.letter({}), 1, 0) == -1);            // no edge 1 -> 0
  CHECK(violation(a, a.letter({"o", "g1", "g2"}), 1, 1) == 0);
  CHECK_THROWS_AS(violation(a, 0, 0, 2), std::invalid_argument);
  CHECK_THROWS_AS(violation(a, 0, -1, 0), std::invalid_argument);
  // The min over all edges q -> q' equals the guard distance of their union.
  std::mt19937 rng(6);
  for (int i = 0; i < 200; ++i) {
    const Letter s = rng() & 0b111;
    Guard all;
    for (int e : a.out(0))
      if (a.edges()[static_cast<std::size_t>(e)].dst == 1) all = all | a.edges()[static_cast<std::size_t>(e)].guard;
    CHECK(violation(a, s, 0, 1) == all.distance(s));
  }
}
