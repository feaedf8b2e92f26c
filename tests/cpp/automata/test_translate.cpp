// LTL -> Büchi translation (automata/translate.hpp) and the reductions (reduce.hpp).
// Sizes on the anchor formulas of the project (reference/anchors.md: Spot 2.13's BA sizes),
// then the property test the issue asks for: seeded random formulas x random lasso words,
// `accepts_lasso(translate(f))` against a direct LTL-on-lasso evaluator written here,
// for the transition-based and the state-based automata and after every reduction.
#include "mvltl/automata/translate.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <ctime>
#include <random>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/ltl/printer.hpp"
#include "../support/ltl_oracle.hpp"

using namespace mvltl;
using automata::Buchi;
using automata::Letter;
using automata::TranslateOptions;
using ltl::Formula;
using ltl::Op;

namespace {

using testing::Lasso;

bool oracle(Formula f, const Lasso& w, const std::vector<std::string>& aps) { return testing::LassoEvaluator(w, aps).holds(f); }

// The word in the automaton's own letters (its APs are a subset of `aps`, in its own order).
Lasso relabel(const Lasso& w, const std::vector<std::string>& aps, const Buchi& a) {
  std::vector<int> to(aps.size());
  for (std::size_t i = 0; i < aps.size(); ++i) to[i] = a.ap_index(aps[i]);
  auto conv = [&](Letter l) {
    Letter out = 0;
    for (std::size_t i = 0; i < aps.size(); ++i)
      if ((l >> i & 1) && to[i] >= 0) out |= Letter{1} << to[i];
    return out;
  };
  Lasso r;
  for (Letter l : w.prefix) r.prefix.push_back(conv(l));
  for (Letter l : w.cycle) r.cycle.push_back(conv(l));
  return r;
}

bool accepts(const Buchi& a, const Lasso& w, const std::vector<std::string>& aps) {
  const Lasso v = relabel(w, aps, a);
  return automata::accepts_lasso(a, v.prefix, v.cycle);
}

Lasso random_lasso(std::mt19937& rng, std::size_t num_aps, int max_prefix = 3, int max_cycle = 4) {
  Lasso w;
  const Letter mask = num_aps >= 64 ? ~Letter{0} : (Letter{1} << num_aps) - 1;
  const int p = static_cast<int>(rng() % static_cast<unsigned>(max_prefix + 1));
  const int c = 1 + static_cast<int>(rng() % static_cast<unsigned>(max_cycle));
  auto letter = [&] { return (static_cast<Letter>(rng()) | static_cast<Letter>(rng()) << 32) & mask; };
  for (int i = 0; i < p; ++i) w.prefix.push_back(letter());
  for (int i = 0; i < c; ++i) w.cycle.push_back(letter());
  return w;
}

std::string show(const Lasso& w, const std::vector<std::string>& aps) {
  std::ostringstream o;
  auto letter = [&](Letter l) {
    o << '{';
    bool first = true;
    for (std::size_t i = 0; i < aps.size(); ++i)
      if (l >> i & 1) { o << (first ? "" : ",") << aps[i]; first = false; }
    o << '}';
  };
  for (Letter l : w.prefix) letter(l);
  o << " (";
  for (Letter l : w.cycle) letter(l);
  o << ")^w";
  return o.str();
}

const std::vector<std::string> kAps = {"a", "b", "c"};

// Random formula of `size` nodes over kAps with every operator (constants 2 leaves in 10).
Formula random_formula(std::mt19937& rng, int size) { return testing::random_formula(rng, size, kAps, 10); }

std::string conj(const std::string& head, const std::string& op, int n) {
  std::string s = head;
  for (int i = 1; i <= n; ++i) s += " & " + op + " g" + std::to_string(i);
  return s;
}
std::string sequence(int n) {
  std::string s = "G!o & F(g1";
  for (int i = 2; i <= n; ++i) s += " & F(g" + std::to_string(i);
  return s + std::string(static_cast<std::size_t>(n), ')');
}

// Compares the automaton with the oracle on `count` random words; returns false (after
// reporting) on the first mismatch.
bool agrees(const Buchi& a, Formula f, std::mt19937& rng, int count, const std::string& what, int max_prefix = 3,
            int max_cycle = 4) {
  const std::vector<std::string> aps = ltl::atomic_propositions(f);
  for (int k = 0; k < count; ++k) {
    const Lasso w = random_lasso(rng, aps.size(), max_prefix, max_cycle);
    const bool expected = oracle(f, w, aps);
    if (accepts(a, w, aps) != expected) {
      UNSCOPED_INFO(what << ": formula " << ltl::to_string(f) << ", word " << show(w, aps) << ": the formula is "
                         << (expected ? "true" : "false") << " but the automaton " << (expected ? "rejects" : "accepts"));
      return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("translate: sizes on the anchor formulas", "[automata][translate]") {
  struct Row {
    std::string formula;
    int states;
  };
  std::vector<Row> rows = {
      {"G !o & GF g1 & GF g2 & GF g3", 3},                    // c
      {"G !o & GF(g1 & F(g2 & F(g3 & F ginit)))", 4},         // b
      {"G!o & F(g1 & F(g2 & F(g3 & F ginit)))", 5},           // a
      {"G!o & F g1 & F g2 & F g3", 8},                        // d
      {"GF p -> GF q", 3},                                    // h1
      {"!(p U q)", 2},                                        // h2
      {"G(p -> F q)", 2},                                     // h3
      {"(p U q) U r", 4},                                     // h4
      {"FG p & GF q", 2},                                     // h5
      {"true", 1},
      {"false", 1},
      {"GF a", 1},
      {"a", 2},
  };
  for (int n = 4; n <= 12; ++n) rows.push_back({conj("G!o", "GF", n), n});  // f-N
  for (int n : {8, 12}) rows.push_back({sequence(n), n + 1});                // e-N
  for (int n : {4, 6, 8}) rows.push_back({conj("G!o", "F", n), 1 << n});     // g-N
  std::mt19937 rng(11);
  for (const Row& r : rows) {
    const Buchi a = automata::translate(r.formula);
    INFO(r.formula << ": " << a.num_states() << " states, " << a.num_edges() << " edges");
    CHECK(a.num_states() == r.states);
    CHECK(a.name() == ltl::to_string(ltl::parse(r.formula)));
    CHECK(agrees(a, ltl::parse(r.formula), rng, a.num_states() > 64 ? 20 : 200, "anchor"));
  }
  // The empty language: one state, no edge. true: one state, an accepting true loop.
  CHECK(automata::translate("false").num_edges() == 0);
  CHECK(automata::translate("a & !a").num_edges() == 0);
  const Buchi t = automata::translate("true");
  REQUIRE(t.num_edges() == 1);
  CHECK(t.edges()[0].guard.is_true());
  CHECK(t.edges()[0].accepting);
}

TEST_CASE("translate: genltl's kr-nlogn and sejk-f at Spot's size, quickly", "[automata][translate]") {
  // Absorption in the tableau (kr-nlogn 2: 13804 generalised states before it, 175 after)
  // and X-hoisting in the simplifier (sejk-f 2: 33 states before, Spot 17). Sizes: Spot 2.13.
  const std::string kr_nlogn_2 =
      "c & X(d | y) & G(y -> X((a | b) & Xz)) & G(z -> X((a | b) & X(c & X(d | y | Gc)))) & "
      "(!d U (d & X(y & XXXXGc))) & F(c & X(!c & (((y -> X((a & F(d & F(y & Xa))) | (b & F(d & F(y & Xb))))) & "
      "(z -> X((a & F(d & F(z & Xa))) | (b & F(d & F(z & Xb)))))) U c))) & "
      "G(!(a & b) & !(a & c) & !(a & d) & !(a & y) & !(a & z) & !(b & c) & !(b & d) & !(b & y) & !(b & z) & "
      "!(c & d) & !(c & y) & !(c & z) & !(d & y) & !(d & z) & !(y & z))";
  TranslateOptions budget;
  budget.max_states = 2000;  // before absorption this stopped here
  const Buchi kr = automata::translate(kr_nlogn_2, budget);
  CHECK(kr.num_states() == 42);
  const std::string sejk_f_2 = "GFa2 U G(GFa1 U G(GFa0 U XXb))";
  const Buchi sejk = automata::translate(sejk_f_2);
  CHECK(sejk.num_states() <= 17);
  std::mt19937 rng(5);
  CHECK(agrees(kr, ltl::parse(kr_nlogn_2), rng, 100, "kr-nlogn 2"));
  CHECK(agrees(sejk, ltl::parse(sejk_f_2), rng, 200, "sejk-f 2"));
}

// a W e (e eventual) is translated both as it is and as G a | e where the simplified formulas
// differ, the smaller kept (session 9; Spot 2.13: 3 states on each).
TEST_CASE("translate: both forms of a W e", "[automata][translate]") {
  CHECK(automata::translate("p2 W FG p3").num_states() == 3);
  CHECK(automata::translate("p3 | ((p0 | p1) W F p3)").num_states() == 3);
  CHECK(automata::translate("F(p3 R F p0)").num_states() == 3);
}

// Operands found redundant by language checks (drop_by_language, session 9; Spot 2.13: 2, 3, 2, 1).
TEST_CASE("translate: operands dropped by language checks", "[automata][translate]") {
  CHECK(automata::translate("G(p0 -> F p1) & ((X p0 U p1) | !X(p0 U (p0 & p1)))").num_states() == 2);  // valid conjunct
  CHECK(automata::translate("FG(G p0 | F !p1 | GF(p0 & X p1))").num_states() == 3);                    // implied disjunct
  CHECK(automata::translate("F a & (G b | F !b)").num_states() == 2);
  CHECK(automata::translate("G(F a | F b) & (F a | F b)").num_states() == 1);
}

// Edges between SCCs made accepting before a last reduction (session 9; Spot 2.13: 4 states).
TEST_CASE("translate: transient edges marked accepting", "[automata][translate]") {
  CHECK(automata::translate("XF p2 & ((!p2 | G p3) R p2)").num_states() == 4);
}

TEST_CASE("translate: errors", "[automata][translate]") {
  CHECK_THROWS_AS(automata::translate("a &"), ltl::ParseError);
  std::string many = "p0";
  for (int i = 1; i < 65; ++i) many += " & F p" + std::to_string(i);
  CHECK_THROWS_AS(automata::translate(many), std::invalid_argument);
  // The automaton's APs are those of the formula as written, even those simplified away.
  CHECK(automata::translate("a | (b & G !b) | c").aps() == std::vector<std::string>{"a", "b", "c"});
}

TEST_CASE("translate: the budget stops a blow-up quickly, naming the limit", "[automata][translate][budget]") {
  auto all_f = [](int n) {
    std::string s = "F a0";
    for (int i = 1; i < n; ++i) s += " & F a" + std::to_string(i);
    return s;
  };
  auto limit_of = [](const std::string& f, const TranslateOptions& o) -> std::string {
    try {
      automata::translate(f, o);
    } catch (const automata::TranslationLimit& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(e.limit() + " = ") != std::string::npos);
      return e.limit();
    }
    return "";
  };
  // Issue 16: 2^14 states and 3^14 edges ran for a minute and 3.4 GB; the default budget
  // stops it at 200 000 edges.
  const std::clock_t t0 = std::clock();  // CPU time: the CI machine is shared
  CHECK(limit_of(all_f(14), {}) == "max_edges");
  CHECK(static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC < 20.0);  // about 3 s; the runaway took over 60 s
  TranslateOptions small;
  small.max_states = 10;
  CHECK(limit_of(all_f(4), small) == "max_states");  // 16 states
  small.max_states = 16;
  CHECK(automata::translate(all_f(4), small).num_states() == 16);  // exactly at the limit
  TranslateOptions few_edges;
  few_edges.max_edges = 50;
  CHECK(limit_of(all_f(4), few_edges) == "max_edges");  // 81 edges
  TranslateOptions quick;
  quick.time_limit = 1e-9;
  CHECK(limit_of(all_f(6), quick) == "time_limit");
  // The state-based split counts too; 0 switches a limit off.
  TranslateOptions sb;
  sb.state_based = true;
  sb.max_states = 2;
  CHECK(limit_of("GF a & GF b", sb) == "max_states");
  TranslateOptions unlimited;
  unlimited.max_states = 0;
  unlimited.max_edges = 0;
  CHECK(automata::translate(all_f(8), unlimited).num_states() == 256);
}

TEST_CASE("translate: the time limit holds within 2x inside every phase, and stop ends it",
          "[automata][translate][budget]") {
  // Issue 27's probe: a0 xor ... xor a12 ran 82 s under a 3 s limit (the guards of 4096 cubes
  // are normalised outside the tableau's checks), a0 <-> ... <-> a13 > 60 s, F a0 & ... & F a16
  // > 120 s (absorption over 2^17 terms).
  auto chain = [](const char* op, int n, const char* prefix) {
    std::string s = std::string(prefix) + "a0";
    for (int i = 1; i < n; ++i) s += std::string(" ") + op + " " + prefix + "a" + std::to_string(i);
    return s;
  };
  TranslateOptions o;
  o.time_limit = 1.0;
  for (const std::string& f : {chain("xor", 13, ""), chain("<->", 14, ""), chain("&", 17, "F ")}) {
    INFO(f);
    const auto t0 = std::chrono::steady_clock::now();
    std::string limit;
    try {
      automata::translate(f, o);
    } catch (const automata::TranslationLimit& e) {
      limit = e.limit();
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(limit == "time_limit");
    CHECK(wall < 2.0 * o.time_limit);
  }
  // The stop request: polled as often, stops with "interrupted".
  TranslateOptions stopped;
  int polls = 0;
  stopped.stop = [&polls] { return ++polls > 3; };
  try {
    automata::translate(chain("xor", 13, ""), stopped);
    FAIL("not stopped");
  } catch (const automata::TranslationLimit& e) {
    CHECK(e.limit() == "interrupted");
  }
  // A translation with nothing to stop is unchanged by a stop that never fires.
  TranslateOptions never;
  never.stop = [] { return false; };
  CHECK(automata::translate("G F a & G F b", never).num_states() == automata::translate("G F a & G F b").num_states());
}

TEST_CASE("translate: random formulas x random lassos agree with the evaluator", "[automata][translate][property]") {
  const unsigned seed = 2024u;
  std::mt19937 rng(seed);
  int cases = 0, accepted = 0;
  for (int i = 0; i < 2500; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 11));  // sizes 2..12
    const Buchi a = automata::translate(f);
    // Words over all three APs, even those not in the formula (they are ignored).
    for (int k = 0; k < 8; ++k) {
      const Lasso w = random_lasso(rng, kAps.size());
      const bool expected = oracle(f, w, kAps);
      ++cases;
      accepted += expected;
      if (accepts(a, w, kAps) != expected)
        FAIL("seed " << seed << " case " << i << ": formula " << ltl::to_string(f) << ", word " << show(w, kAps)
                     << ": the formula is " << (expected ? "true" : "false") << " but the automaton "
                     << (expected ? "rejects" : "accepts"));
    }
    // Every state of the reduced automaton is useful (or the language is empty).
    const auto live = automata::has_accepting_lasso(a);
    if (a.num_edges() > 0)
      for (bool b : live)
        if (!b) FAIL("seed " << seed << " case " << i << ": " << ltl::to_string(f) << " keeps a useless state");
  }
  CHECK(cases == 20000);
  CHECK(accepted > cases / 5);  // both outcomes are well represented
  CHECK(accepted < cases * 4 / 5);
}

// The iterated simulation and cosimulation of the generalised automaton (with little brothers
// in both directions) and the cosimulation of the Büchi automaton (session 8, issue 15) are
// checked here on formulas that reach them: recurrence and persistence formulas (GF, FG, U/R
// under G), with the WDBA off so that it cannot hide a wrong tableau-side automaton, and 16
// words per formula (the other property tests take 6 to 8).
TEST_CASE("translate: iterated (co)simulation of the generalised automaton keeps the language", "[automata][translate][property]") {
  const unsigned seed = 8088u;
  std::mt19937 rng(seed);
  TranslateOptions no_wdba;
  no_wdba.minimize_obligations = false;
  int shrank = 0;
  for (int i = 0; i < 1500; ++i) {
    Formula f = random_formula(rng, 3 + static_cast<int>(rng() % 10));
    switch (rng() % 4) {
      case 0: f = ltl::mk_unary(Op::G, ltl::mk_unary(Op::F, f)); break;
      case 1: f = ltl::mk_unary(Op::F, ltl::mk_unary(Op::G, f)); break;
      case 2: f = ltl::mk_unary(Op::G, f); break;
      default: break;
    }
    const std::string tag = "seed " + std::to_string(seed) + " case " + std::to_string(i);
    const Buchi a = automata::translate(f, no_wdba);
    if (!agrees(a, f, rng, 16, tag)) FAIL(tag << ": the automaton disagrees with the evaluator");
    TranslateOptions unreduced;
    unreduced.reduce = false;
    if (a.num_states() < automata::translate(f, unreduced).num_states()) ++shrank;
  }
  CHECK(shrank > 50);
}

namespace {
// A random syntactic guarantee over kAps: literals, &, |, X, F, U, M (U and M with guarantee sides).
Formula random_guarantee(std::mt19937& rng, int size) {
  if (size <= 1) {
    Formula p = ltl::mk_ap(kAps[rng() % kAps.size()]);
    return rng() % 2 ? p : ltl::mk_not(p);
  }
  const int left = 1 + static_cast<int>(rng() % static_cast<unsigned>(size - 1 > 0 ? size - 1 : 1));
  switch (rng() % 7) {
    case 0: return ltl::mk_unary(Op::X, random_guarantee(rng, size - 1));
    case 1: return ltl::mk_unary(Op::F, random_guarantee(rng, size - 1));
    case 2: return ltl::mk_and(random_guarantee(rng, left), random_guarantee(rng, size - left));
    case 3: return ltl::mk_or(random_guarantee(rng, left), random_guarantee(rng, size - left));
    case 4: return ltl::mk_binary(Op::U, random_guarantee(rng, left), random_guarantee(rng, size - left));
    case 5: return ltl::mk_binary(Op::M, random_guarantee(rng, left), random_guarantee(rng, size - left));
    default: return ltl::mk_unary(Op::X, ltl::mk_unary(Op::X, random_guarantee(rng, size - 1)));
  }
}
}  // namespace

// GF(guarantee) through the redirected minimal WDBA of F(guarantee) (session 8, Spot's
// gf-guarantee): random guarantees, with X-chains, against the evaluator.
TEST_CASE("translate: GF(guarantee) agrees with the evaluator", "[automata][translate][property]") {
  const unsigned seed = 7117u;
  std::mt19937 rng(seed);
  for (int i = 0; i < 1500; ++i) {
    const Formula g = random_guarantee(rng, 2 + static_cast<int>(rng() % 8));
    const Formula f = ltl::mk_unary(Op::G, ltl::mk_unary(Op::F, g));
    const std::string tag = "seed " + std::to_string(seed) + " case " + std::to_string(i);
    if (!agrees(automata::translate(f), f, rng, 16, tag)) FAIL(tag << ": the automaton disagrees with the evaluator");
  }
  // genltl's gf-equiv-xn (Spot 2.13: 2, 4, 7 states; 9 for X^4).
  CHECK(automata::translate("GF(a <-> Xa)").num_states() == 2);
  CHECK(automata::translate("GF(a <-> XXa)").num_states() == 4);
  CHECK(automata::translate("GF(a <-> XXXa)").num_states() == 7);
  CHECK(automata::translate("GF(a <-> XXXXa)").num_states() == 9);
}

namespace {
Formula x_power(Formula f, int k) {
  for (int i = 0; i < k; ++i) f = ltl::mk_unary(Op::X, f);
  return f;
}
// X-heavy guarantees, where the history replay of gf_guarantee matters: Boolean combinations of
// literals under X^0..X^3, `l <-> X^k l'` and `l xor X^k l'`, now and then under F, X or inside
// a U (genltl's gf-equiv-xn is `a <-> X^n a`).
Formula random_x_guarantee(std::mt19937& rng, int size) {
  auto literal = [&] {
    Formula p = ltl::mk_ap(kAps[rng() % kAps.size()]);
    return rng() % 2 ? p : ltl::mk_not(p);
  };
  if (size <= 1) return x_power(literal(), static_cast<int>(rng() % 4));
  const int left = 1 + static_cast<int>(rng() % static_cast<unsigned>(size - 1 > 0 ? size - 1 : 1));
  switch (rng() % 9) {
    case 0:
    case 1: return ltl::mk_and({random_x_guarantee(rng, left), random_x_guarantee(rng, size - left)});
    case 2:
    case 3: return ltl::mk_or({random_x_guarantee(rng, left), random_x_guarantee(rng, size - left)});
    case 4: return ltl::mk_binary(Op::Equiv, literal(), x_power(literal(), 1 + static_cast<int>(rng() % 3)));
    case 5: return ltl::mk_binary(Op::Xor, literal(), x_power(literal(), 1 + static_cast<int>(rng() % 3)));
    case 6: return ltl::mk_unary(Op::X, random_x_guarantee(rng, size - 1));
    case 7: return ltl::mk_unary(Op::F, random_x_guarantee(rng, size - 1));
    default: return ltl::mk_binary(Op::U, random_x_guarantee(rng, left), random_x_guarantee(rng, size - left));
  }
}
}  // namespace

// The history replay of gf_guarantee (session 9): a redirected edge restarts the WDBA of F g
// hlen letters back, which is only sound when those letters are the real ones on every run of
// the final automaton. X-heavy guarantees against the evaluator, on longer words (prefix up to
// 6, cycle up to 8 letters) so that windows of several letters recur in different contexts.
TEST_CASE("translate: GF(X-heavy guarantee) agrees with the evaluator", "[automata][translate][property]") {
  const unsigned seed = 9229u;
  std::mt19937 rng(seed);
  for (const char* text : {"GF(a <-> Xa)", "GF(a <-> XXa)", "GF(a <-> XXXa)", "GF(a <-> XXXXa)", "GF((a & Xb) | XXc)",
                           "GF(a xor XXb)", "GF((a & XXb) | (!a & Xc))", "GF(a & X(b <-> XXa))"}) {
    const Formula f = ltl::parse(text);
    if (!agrees(automata::translate(f), f, rng, 400, text, 6, 8)) FAIL(text << ": the automaton disagrees with the evaluator");
  }
  for (int i = 0; i < 1500; ++i) {
    const Formula g = random_x_guarantee(rng, 2 + static_cast<int>(rng() % 6));
    const Formula f = ltl::mk_unary(Op::G, ltl::mk_unary(Op::F, g));
    const std::string tag = "seed " + std::to_string(seed) + " case " + std::to_string(i);
    if (!agrees(automata::translate(f), f, rng, 24, tag, 6, 8)) FAIL(tag << ": the automaton disagrees with the evaluator");
  }
}

TEST_CASE("translate: state-based variant agrees with the evaluator", "[automata][translate][property]") {
  const unsigned seed = 4242u;
  std::mt19937 rng(seed);
  TranslateOptions sb;
  sb.state_based = true;
  for (int i = 0; i < 2000; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 11));
    const Buchi a = automata::translate(f, sb);
    if (!a.is_state_based()) FAIL("seed " << seed << " case " << i << ": " << ltl::to_string(f) << " is not state-based");
    for (int k = 0; k < 6; ++k) {
      const Lasso w = random_lasso(rng, kAps.size());
      const bool expected = oracle(f, w, kAps);
      if (accepts(a, w, kAps) != expected)
        FAIL("seed " << seed << " case " << i << ": state-based automaton of " << ltl::to_string(f) << " on "
                     << show(w, kAps) << ": formula " << (expected ? "true" : "false"));
    }
  }
  // State-based sizes of two anchors: one extra state at most per accepting level.
  CHECK(automata::translate("GF a", sb).num_states() == 2);
  CHECK(automata::translate("G !o & GF g1 & GF g2 & GF g3", sb).is_state_based());
}

TEST_CASE("translate: options (no simplification / no reduction) keep the language", "[automata][translate][property]") {
  const unsigned seed = 99u;
  std::mt19937 rng(seed);
  TranslateOptions raw;
  raw.simplify = false;
  raw.reduce = false;
  TranslateOptions nosimp;
  nosimp.simplify = false;
  for (int i = 0; i < 600; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 11));
    const std::string tag = "seed " + std::to_string(seed) + " case " + std::to_string(i);
    if (!agrees(automata::translate(f, raw), f, rng, 6, tag + " (no simplify, no reduce)"))
      FAIL(tag << ": mismatch without simplification or reduction");
    if (!agrees(automata::translate(f, nosimp), f, rng, 6, tag + " (no simplify)"))
      FAIL(tag << ": mismatch without simplification");
  }
}

TEST_CASE("reductions preserve acceptance and are idempotent in size", "[automata][reduce][property]") {
  const unsigned seed = 31337u;
  std::mt19937 rng(seed);
  TranslateOptions raw;
  raw.reduce = false;
  struct Stat { int shrank = 0; int not_idempotent = 0; };
  Stat reduce_stat, sim_stat, bisim_stat, sb_stat, cosim_stat;
  for (int i = 0; i < 1500; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 11));
    const Buchi a = automata::translate(f, raw);
    const std::string tag = "seed " + std::to_string(seed) + " case " + std::to_string(i) + " " + ltl::to_string(f);
    struct Variant { const char* name; Buchi b; Buchi again; Stat* stat; };
    const Buchi red = automata::reduce(a);
    const Buchi sim = automata::reduce_direct_simulation(a);
    const Buchi bis = automata::merge_bisimilar_states(a);
    const Buchi cos = automata::reduce_cosimulation(a);
    const Buchi sb = automata::to_state_based(a);
    std::vector<Variant> variants = {
        {"reduce", red, automata::reduce(red), &reduce_stat},
        {"reduce_direct_simulation", sim, automata::reduce_direct_simulation(sim), &sim_stat},
        {"merge_bisimilar_states", bis, automata::merge_bisimilar_states(bis), &bisim_stat},
        {"reduce_cosimulation", cos, automata::reduce_cosimulation(cos), &cosim_stat},
        {"to_state_based", sb, automata::to_state_based(sb), &sb_stat},
        {"remove_useless_states", automata::remove_useless_states(a), automata::remove_useless_states(automata::remove_useless_states(a)), nullptr},
        {"drop_dominated_edges", automata::drop_dominated_edges(a), automata::drop_dominated_edges(automata::drop_dominated_edges(a)), nullptr},
        {"mark_transient_edges", automata::mark_transient_edges(a, true), automata::mark_transient_edges(automata::mark_transient_edges(a, true), true), nullptr},
        {"mark_transient_edges(false)", automata::mark_transient_edges(a, false), automata::mark_transient_edges(automata::mark_transient_edges(a, false), false), nullptr},
        {"reduce(mark_transient_edges)", automata::reduce(automata::mark_transient_edges(red, true)), automata::reduce(automata::reduce(automata::mark_transient_edges(red, true))), nullptr},
    };
    CHECK(sb.is_state_based());
    for (const Variant& v : variants) {
      if (v.b.num_states() > a.num_states()) {
        if (std::string(v.name) != "to_state_based") FAIL(tag << ": " << v.name << " grew the automaton");
      }
      if (v.stat && v.b.num_states() < a.num_states()) ++v.stat->shrank;
      // One round of direct simulation is not idempotent: merging states can turn an edge
      // into a little brother of the merged sibling, or make two states mutually simulating,
      // which only the next round sees (see the hand-built case below). A second round must
      // not grow the automaton; every other reduction must leave its own output unchanged.
      const bool one_round = std::string(v.name) == "reduce_direct_simulation" || std::string(v.name) == "reduce_cosimulation";
      const bool same = v.again.num_states() == v.b.num_states() && v.again.num_edges() == v.b.num_edges();
      if (!same) {
        if (v.stat) ++v.stat->not_idempotent;
        const bool grew = v.again.num_states() > v.b.num_states() || v.again.num_edges() > v.b.num_edges();
        if (!one_round || grew)
          FAIL(tag << ": " << v.name << " twice: " << v.b.num_states() << "/" << v.b.num_edges() << " -> "
                   << v.again.num_states() << "/" << v.again.num_edges());
      }
      for (int k = 0; k < 6; ++k) {
        const Lasso w = random_lasso(rng, kAps.size());
        const bool expected = oracle(f, w, kAps);
        if (accepts(v.b, w, kAps) != expected) FAIL(tag << ": " << v.name << " changed the language on " << show(w, kAps));
        if (accepts(v.again, w, kAps) != expected) FAIL(tag << ": " << v.name << " twice changed the language on " << show(w, kAps));
      }
    }
  }
  CHECK(reduce_stat.shrank > 50);
  CHECK(sim_stat.shrank > 10);
  CHECK(cosim_stat.shrank > 10);
  CHECK(reduce_stat.not_idempotent == 0);
  if (sim_stat.not_idempotent > 0) WARN(sim_stat.not_idempotent << " automata shrank in a second round of direct simulation");
}

TEST_CASE("reductions on hand-built automata", "[automata][reduce]") {
  using automata::Guard;
  const Guard a = Guard::literal(0, true), na = Guard::literal(0, false), t = Guard::truth();
  SECTION("unreachable and dead states are removed") {
    Buchi x({"a"}, 4, 0);
    x.add_edge(0, 1, a, false);
    x.add_edge(1, 1, t, true);
    x.add_edge(0, 2, na, false);  // 2 is a dead end
    x.add_edge(3, 3, t, true);    // 3 is unreachable
    const Buchi r = automata::remove_useless_states(x);
    CHECK(r.num_states() == 2);
    CHECK(r.num_edges() == 2);
    CHECK(r.initial() == 0);
  }
  SECTION("the empty language gives one state and no edge") {
    Buchi x({"a"}, 2, 0);
    x.add_edge(0, 1, a, true);
    x.add_edge(1, 1, t, false);
    const Buchi r = automata::reduce(x);
    CHECK(r.num_states() == 1);
    CHECK(r.num_edges() == 0);
  }
  SECTION("bisimilar states merge") {
    // 0 -a-> 1, 0 -!a-> 2, 1 and 2 both loop on true accepting: 1 ~ 2.
    Buchi x({"a"}, 3, 0);
    x.add_edge(0, 1, a, false);
    x.add_edge(0, 2, na, false);
    x.add_edge(1, 1, t, true);
    x.add_edge(2, 2, t, true);
    const Buchi r = automata::merge_bisimilar_states(x);
    CHECK(r.num_states() == 2);
    // 0 --true--> 1 is simulated by 1's accepting loop, but not the other way round: direct
    // simulation merges only mutually simulating states, so two states remain.
    CHECK(automata::reduce(x).num_states() == 2);
  }
  SECTION("dominated edges lose the letters an accepting sibling offers") {
    Buchi x({"a"}, 1, 0);
    x.add_edge(0, 0, t, false);
    x.add_edge(0, 0, a, true);
    const Buchi r = automata::drop_dominated_edges(x);
    REQUIRE(r.num_edges() == 2);
    for (const auto& e : r.edges()) CHECK(e.guard == (e.accepting ? a : na));
  }
  SECTION("siblings together make a little brother") {
    // 0 -true-> 0, 0 -a-> 1, 0 -!a-> 2, 1 and 2 accepting true loops. 1 and 2 both strictly
    // simulate 0, and together 0 -a-> 1 and 0 -!a-> 2 offer every letter of 0 -true-> 0, so
    // one round drops that loop (with single-sibling little brothers only, it took a second
    // round, after 1 and 2 were merged and 0's two edges joined into 0 -true-> 1).
    Buchi x({"a"}, 3, 0);
    x.add_edge(0, 0, t, false);
    x.add_edge(0, 1, a, false);
    x.add_edge(0, 2, na, false);
    x.add_edge(1, 1, t, true);
    x.add_edge(2, 2, t, true);
    const Buchi once = automata::reduce_direct_simulation(x);
    CHECK(once.num_states() == 2);
    CHECK(once.num_edges() == 2);
    for (const auto& e : once.edges()) CHECK((e.src != e.dst || e.accepting));  // no non-accepting loop on 0
    CHECK(automata::reduce(x).num_edges() == 2);
  }
  SECTION("cosimulation drops an incoming little brother") {
    // 0 -a-> 1 and 0 -a-> 2, 1 -a-> 3 (not accepting) and 2 -a-> 3 (accepting), 3 an accepting
    // a-loop. 2 strictly cosimulates 1 (same pasts; 1's single incoming edge is matched by
    // 2's), so 1 -a-> 3 is covered, at least as accepting, by 2 -a-> 3, and is dropped: 1
    // becomes useless and goes.
    Buchi x({"a"}, 4, 0);
    x.add_edge(0, 1, a, false);
    x.add_edge(0, 2, a, true);
    x.add_edge(1, 3, a, false);
    x.add_edge(2, 3, a, true);
    x.add_edge(3, 3, a, true);
    const Buchi r = automata::reduce_cosimulation(x);
    CHECK(r.num_states() == 3);
    CHECK(r.num_edges() == 3);
    CHECK(automata::accepts_lasso(r, {}, {automata::Letter{1}}));  // a^w
  }
  SECTION("to_state_based splits by the entering edge") {
    Buchi x({"a"}, 1, 0);
    x.add_edge(0, 0, a, true);
    x.add_edge(0, 0, na, false);
    const Buchi s = automata::to_state_based(x);
    CHECK(s.is_state_based());
    CHECK(s.num_states() == 2);
    CHECK(s.accepting_states().size() == 1);
    CHECK(automata::accepts_lasso(s, {}, {0, 1}));
    CHECK_FALSE(automata::accepts_lasso(s, {1}, {0}));
    // Identity on a state-based automaton.
    const Buchi again = automata::to_state_based(s);
    CHECK(again.num_states() == s.num_states());
    CHECK(again.num_edges() == s.num_edges());
  }
}
