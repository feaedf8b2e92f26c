// NNF and the rewriting simplifications (ltl/simplify.hpp): NNF of every operator, one
// row per rule of the header's list (expected normal form, and the rule checked to be an
// equivalence on random lasso words), idempotence and equivalence on seeded random
// formulas, and syntactic implication: examples both ways and soundness on random words.
#include "mvltl/ltl/simplify.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/ltl/printer.hpp"
#include "../support/ltl_oracle.hpp"

using namespace mvltl::ltl;
namespace testing = mvltl::testing;

namespace {

// The oracle (tests/cpp/support/ltl_oracle.hpp) over three APs.
const std::vector<std::string> kAps = {"a", "b", "c"};
using testing::Lasso;

Lasso random_lasso(std::mt19937& rng) {
  Lasso w;
  const int p = static_cast<int>(rng() % 4), c = 1 + static_cast<int>(rng() % 4);
  for (int i = 0; i < p; ++i) w.prefix.push_back(rng() % 8);
  for (int i = 0; i < c; ++i) w.cycle.push_back(rng() % 8);
  return w;
}

// A fixed pool of lasso words shared by the equivalence checks (every shape up to 3+4).
const std::vector<Lasso>& words() {
  static const std::vector<Lasso> w = [] {
    std::mt19937 rng(99);
    std::vector<Lasso> out;
    for (int i = 0; i < 300; ++i) out.push_back(random_lasso(rng));
    return out;
  }();
  return w;
}

// The first word on which f and g differ, as text; empty when none does.
std::string difference(Formula f, Formula g) {
  for (const Lasso& w : words()) {
    testing::LassoEvaluator ev(w, kAps);
    if (ev.holds(f) != ev.holds(g)) {
      std::string s = "word ";
      for (auto l : w.prefix) s += "{" + std::to_string(l) + "}";
      s += " (";
      for (auto l : w.cycle) s += "{" + std::to_string(l) + "}";
      return s + ")^w";
    }
  }
  return {};
}

Formula random_formula(std::mt19937& rng, int size) { return testing::random_formula(rng, size, kAps, 8); }

bool in_nnf(Formula f) {
  if (f->op == Op::Implies || f->op == Op::Equiv || f->op == Op::Xor) return false;
  if (f->op == Op::Not && f->kids[0]->op != Op::Ap) return false;
  for (Formula k : f->kids)
    if (!in_nnf(k)) return false;
  return true;
}

Formula P(const char* s) { return parse(s); }

}  // namespace

TEST_CASE("nnf of every operator", "[ltl][simplify]") {
  struct Row { const char* in; const char* out; };
  const Row rows[] = {
      {"!true", "false"},
      {"!false", "true"},
      {"!!a", "a"},
      {"!a", "!a"},
      {"!X a", "X !a"},
      {"!F a", "G !a"},
      {"!G a", "F !a"},
      {"!(a U b)", "!a R !b"},
      {"!(a R b)", "!a U !b"},
      {"!(a W b)", "!a M !b"},
      {"!(a M b)", "!a W !b"},
      {"!(a & b & c)", "!a | !b | !c"},
      {"!(a | b)", "!a & !b"},
      {"a -> b", "!a | b"},
      {"!(a -> b)", "a & !b"},
      {"a <-> b", "(a & b) | (!a & !b)"},
      {"!(a <-> b)", "(a & !b) | (!a & b)"},
      {"a xor b", "(a & !b) | (!a & b)"},
      {"!(a xor b)", "(a & b) | (!a & !b)"},
      {"!G(a -> X F b)", "F(a & X G !b)"},
      {"!(a U (b R !c))", "!a R (!b U c)"},
      {"X(a -> b) U !(c W a)", "X(!a | b) U (!c M !a)"},
  };
  for (const Row& r : rows) {
    INFO(r.in << "  =>  " << to_string(nnf(P(r.in))));
    CHECK(nnf(P(r.in)) == P(r.out));
  }
  // On random formulas: the result is in NNF, flagged so, and equivalent.
  std::mt19937 rng(5);
  for (int i = 0; i < 400; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 12));
    Formula g = nnf(f);
    INFO("seed 5 case " << i << ": " << to_string(f) << "  =>  " << to_string(g));
    CHECK(in_nnf(g));
    CHECK(g->nnf);
    CHECK(nnf(g) == g);
    CHECK(difference(f, g).empty());
  }
}

TEST_CASE("simplify: each rule gives its normal form", "[ltl][simplify]") {
  struct Row { const char* in; const char* out; };
  // e = eventual, u = universal, s = suspendable (both); see simplify.hpp.
  const Row rows[] = {
      // F e = e, G u = u, X s = s
      {"F GF a", "GF a"},
      {"F(F a & F b)", "F a & F b"},
      {"F X F a", "X F a"},
      {"G FG a", "FG a"},
      {"G(G a | G b)", "G a | G b"},
      {"X GF a", "GF a"},
      {"X FG a", "FG a"},
      {"X(GF a & FG b)", "GF a & FG b"},
      // a U e = e, a R u = u
      {"a U F b", "F b"},
      {"a U GF b", "GF b"},
      {"a R G b", "G b"},
      {"a R FG b", "FG b"},
      // a R e is eventual, a U u universal, a M b universal when both sides are (session 9)
      {"F(a R F b)", "a R F b"},
      {"G(a U G b)", "a U G b"},
      {"G(G a M G b)", "G a M G b"},
      // F a | F b = F(a | b), G a & G b = G(a & b), X a & X b = X(a & b), X a | X b = X(a | b)
      {"F a | F b", "F(a | b)"},
      {"G a & G b", "G(a & b)"},
      {"X a & X b", "X(a & b)"},
      {"X a | X b", "X(a | b)"},
      // GF(a & e) = GF a & G e, FG(a | u) = FG a | F u
      {"GF(a & F b)", "GF a & GF b"},
      {"G F(a & F(b & F c))", "GF a & GF b & GF c"},
      {"FG(a | G b)", "F(G a | G b)"},  // = FG a | FG b, then F x | F y = F(x | y)
      // F(a & s) = F a & s, G(a | s) = G a | s
      {"F(a & GF b)", "F a & GF b"},
      {"G(a | GF b)", "G a | GF b"},
      // a U (a U b) = a U b, (a U b) U b = a U b, a R (a R b) = a R b, (a R b) R b = a R b
      {"a U (a U b)", "a U b"},
      {"(a U b) U b", "a U b"},
      {"a R (a R b)", "a R b"},
      {"(a R b) R b", "a R b"},
      // (a U c) & (b U c) = (a & b) U c and its dual (a R c) | (b R c) = (a | b) R c.
      // simplify.hpp also lists "(a R b) | (a R c) = a R (b | c)", which is not an
      // equivalence (b, c alternating, never a): the code rightly does not apply it.
      {"(a U c) & (b U c)", "(a & b) U c"},
      {"(a R b) | (a R c)", "(a R b) | (a R c)"},
      // ... and the other rules of simplify.cpp
      {"(a R b) & (a R c)", "a R (b & c)"},
      {"(a U b) | (a U c)", "a U (b | c)"},
      {"(a R c) | (b R c)", "(a | b) R c"},
      {"F X a", "X F a"},
      {"G X a", "X G a"},
      {"F(a U b)", "F b"},
      {"F(a M b)", "F(a & b)"},
      {"F(F a | b)", "F(a | b)"},
      {"G(a R b)", "G b"},
      {"G(a W b)", "G(a | b)"},
      {"G(a & G b)", "G(a & b)"},
      {"G(a & F b)", "G a & GF b"},
      {"G a W b", "G a | b"},
      {"a W F b", "G a | F b"},
      {"F a M b", "F a & b"},
      {"G b | (a M b)", "a R b"},
      {"G a | (a U b)", "a W b"},
      {"G !a | F(a & F b)", "!a W (a & F b)"},  // G b | F(!b & e) = b W (!b & e), e eventual
      {"GF a | GF b", "GF(a | b)"},
      {"FG a & FG b", "FG(a & b)"},
      {"X a U X b", "X(a U b)"},
      {"X a R X b", "X(a R b)"},
      // a suspendable side counts as an X (s = X s): the X-chain moves in front (sejk-f)
      {"GF a U X b", "X(GF a U b)"},
      {"GF a U XX b", "XX(GF a U b)"},
      {"X b M GF a", "X(b M GF a)"},
      {"G(GF a U XX b)", "XXG(GF a U b)"},
      {"(a & b) U b", "b"},
      {"a R (a & b)", "a & b"},
      {"b W (a | b)", "a | b"},
      {"a M (a & b)", "a & b"},
      // a U (b | G a) = a W b, a W (b | G a) = a W b, a R (b & F a) = a M b, a M (b & F a) = a M b
      // (Spot's rules; genltl's dac patterns "... U (p2 | G ...)"), and a U G a = a W G a = G a,
      // a R F a = a M F a = F a
      {"a U (b | G a)", "a W b"},
      {"(a | c) U (b | G(a | c) | d)", "(a | c) W (b | d)"},
      {"a W (b | G a)", "a W b"},
      {"a R (b & F a)", "a M b"},
      {"a M (b & F a)", "a M b"},
      {"a U G a", "G a"},
      {"a W G a", "G a"},
      {"a R F a", "F a"},
      {"a M F a", "F a"},
      // removal of implied conjuncts / disjuncts, contradictions, tautologies
      {"a & (a | b)", "a"},
      {"a | (a & b)", "a"},
      {"F a & a", "a"},
      {"F a | a", "F a"},
      {"G a & a", "G a"},
      {"G a | a", "a"},
      {"(a U b) & F b", "a U b"},
      {"a & G !a", "false"},
      {"F a | G !a", "true"},
      {"X a & X !a", "false"},
  };
  for (const Row& r : rows) {
    Formula in = P(r.in);
    Formula got = simplify(in);
    INFO(r.in << "  =>  " << to_string(got) << "   (expected " << r.out << ")");
    CHECK(got == P(r.out));
    CHECK(difference(in, got).empty());
  }
}

TEST_CASE("simplify: the header's R-disjunction rule is not an equivalence", "[ltl][simplify]") {
  // Documents the wrong line of simplify.hpp: a R (b | c) holds on (b c)^w, neither disjunct does.
  CHECK_FALSE(difference(P("(a R b) | (a R c)"), P("a R (b | c)")).empty());
  CHECK(simplify(P("(a R b) | (a R c)")) != P("a R (b | c)"));
}

TEST_CASE("simplify: idempotent and equivalent on random formulas", "[ltl][simplify]") {
  const unsigned seed = 12345u;
  std::mt19937 rng(seed);
  int not_idempotent = 0;
  for (int i = 0; i < 3000; ++i) {
    Formula f = random_formula(rng, 2 + static_cast<int>(rng() % 14));
    Formula s = simplify(f);
    INFO("seed " << seed << " case " << i << ": " << to_string(f) << "  =>  " << to_string(s));
    REQUIRE(in_nnf(s));
    const std::string diff = difference(f, s);
    if (!diff.empty()) FAIL("not equivalent on " << diff);
    Formula ss = simplify(s);
    if (ss != s) {
      ++not_idempotent;
      if (not_idempotent <= 5) WARN("not idempotent: " << to_string(s) << "  =>  " << to_string(ss));
      CHECK(difference(s, ss).empty());
    }
  }
  CHECK(not_idempotent == 0);
}

TEST_CASE("simplify: the anchor formulas", "[ltl][simplify]") {
  CHECK(simplify(P("G!o & GF(g1 & F(g2 & F(g3 & F ginit)))")) == P("G!o & GF g1 & GF g2 & GF g3 & GF ginit"));
  CHECK(simplify(P("GF p -> GF q")) == P("F(G !p | GF q)"));
  CHECK(simplify(P("G(a & b) & G(c)")) == P("G(a & b & c)"));
  CHECK(simplify(P("!(p U q)")) == P("!p R !q"));
  CHECK(simplify(simplify(P("G!o & F g1 & F g2 & F g3"))) == simplify(P("G!o & F g1 & F g2 & F g3")));
}

TEST_CASE("implies: examples", "[ltl][simplify]") {
  struct Row { const char* a; const char* b; bool expected; };
  const Row rows[] = {
      {"a", "a", true},
      {"a", "a | b", true},
      {"a & b", "a", true},
      {"a & b", "a | c", true},
      {"false", "a", true},
      {"a", "true", true},
      {"G a", "a", true},
      {"G a", "F a", true},
      {"G a", "X a", true},
      {"G a", "G(a | b)", true},
      {"a", "F a", true},
      {"X a", "X(a | b)", true},
      {"b", "a U b", true},
      {"a U b", "F b", true},
      {"a U b", "(a | c) U b", true},
      {"G b", "a R b", true},
      {"a & b", "a R b", true},
      {"a U b", "a W b", true},
      {"G a", "a W b", true},
      {"F a & F b", "F a", true},
      {"G F a", "F a", true},
      // and not
      {"a", "b", false},
      {"F a", "a", false},
      {"a | b", "a", false},
      {"F a", "G a", false},
      {"a", "X a", false},
      {"a U b", "a", false},
      {"a R b", "G b", false},
      {"a W b", "a U b", false},
      {"true", "a", false},
      {"a", "false", false},
      {"F a", "G F a", false},
  };
  for (const Row& r : rows) {
    INFO(r.a << "  =>  " << r.b);
    CHECK(implies(nnf(P(r.a)), nnf(P(r.b))) == r.expected);
  }
}

TEST_CASE("implies: sound on random formulas and words", "[ltl][simplify]") {
  const unsigned seed = 777u;
  std::mt19937 rng(seed);
  int positives = 0;
  for (int i = 0; i < 6000; ++i) {
    Formula x = nnf(random_formula(rng, 1 + static_cast<int>(rng() % 7)));
    Formula y = nnf(random_formula(rng, 1 + static_cast<int>(rng() % 7)));
    if (!implies(x, y)) continue;
    ++positives;
    for (const Lasso& w : words()) {
      testing::LassoEvaluator ev(w, kAps);
      if (ev.holds(x) && !ev.holds(y)) FAIL("seed " << seed << " case " << i << ": implies(" << to_string(x) << ", " << to_string(y) << ") is wrong");
    }
  }
  CHECK(positives > 100);
}

TEST_CASE("simplify: KeepEventualWeakUntil keeps a W e", "[ltl][simplify]") {
  CHECK(simplify(P("a W F b")) == P("G a | F b"));
  {
    const KeepEventualWeakUntil keep;
    CHECK(simplify(P("a W F b")) == P("a W F b"));
    CHECK(simplify(P("p2 W FG p3")) == P("p2 W FG p3"));
    {
      const KeepEventualWeakUntil nested;
      CHECK(simplify(P("a W F b")) == P("a W F b"));
    }
    CHECK(simplify(P("a W F b")) == P("a W F b"));
    CHECK(simplify(P("G(a W F b)")) == P("G(a | F b)"));  // G(a W b) = G(a | b) still applies
  }
  CHECK(simplify(P("a W F b")) == P("G a | F b"));  // the variant's cache is separate
}
