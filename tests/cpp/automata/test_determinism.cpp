// Determinism of the translation (issue 12, item 4): the automaton, down to the order of its
// states and edges, depends on the formula only, never on what the process built before.
// Formulas are hash-consed and their intern ids are creation order, so a translator that
// ordered anything by id (or by address) would print another HOA text for the same formula
// after other translations. A process cannot empty its intern table, so each round below
// writes its formulas over fresh AP names (a prefix of its own): their nodes are new, and
// their ids follow that round's order of construction. The rounds build the same formulas
// in different orders, after different other translations, and must print the same text
// once the prefix is removed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/ltl/printer.hpp"
#include "../support/ltl_oracle.hpp"

using namespace mvltl;
using ltl::Formula;

namespace {

// The formula with every AP name prefixed, rebuilt bottom-up (children left to right).
Formula prefixed(Formula f, const std::string& prefix) {
  std::vector<Formula> k;
  for (Formula c : f->kids) k.push_back(prefixed(c, prefix));
  switch (f->op) {
    case ltl::Op::True: case ltl::Op::False: return f;
    case ltl::Op::Ap: return ltl::mk_ap(prefix + f->name);
    case ltl::Op::Not: case ltl::Op::X: case ltl::Op::F: case ltl::Op::G: return ltl::mk_unary(f->op, k[0]);
    case ltl::Op::And: return ltl::mk_and(k);
    case ltl::Op::Or: return ltl::mk_or(k);
    default: return ltl::mk_binary(f->op, k[0], k[1]);
  }
}

std::string without(std::string text, const std::string& prefix) {
  for (std::size_t at; (at = text.find(prefix)) != std::string::npos;) text.erase(at, prefix.size());
  return text;
}

// The paper's formulas and seeded random ones (over a, b, c), unprefixed.
std::vector<Formula> formulas() {
  std::vector<Formula> out;
  for (const char* s : {"G !o & F(g1 & F(g2 & F(g3 & F ginit)))", "G !o & GF(g1 & F(g2 & F(g3 & F ginit)))",
                        "G !o & F g1 & F g2 & F g3", "G !o & GF g1 & GF g2 & GF g3", "GF p -> GF q",
                        "G((p0 & XFp1) -> XF(p1 & Fp2))", "(p U q) U r", "FG p & GF q"})
    out.push_back(ltl::parse(s));
  std::mt19937 rng(1212);
  const std::vector<std::string> aps = {"a", "b", "c"};
  for (int i = 0; i < 60; ++i) out.push_back(testing::random_formula(rng, 4 + static_cast<int>(rng() % 12), aps, 10));
  return out;
}

// HOA texts (prefix removed) of `fs` translated over `prefix`, in `order`, after translating
// `before` (also over `prefix`, so that they share and pre-empt the round's nodes).
std::vector<std::string> round(const std::vector<Formula>& fs, const std::vector<std::size_t>& order,
                               const std::vector<Formula>& before, const std::string& prefix,
                               const automata::TranslateOptions& options) {
  for (Formula b : before) automata::translate(prefixed(b, prefix), options);
  std::vector<std::string> out(fs.size());
  for (std::size_t i : order) out[i] = without(automata::to_hoa(automata::translate(prefixed(fs[i], prefix), options)), prefix);
  return out;
}

}  // namespace

TEST_CASE("translate: the automaton does not depend on earlier translations", "[automata][translate][determinism]") {
  const std::vector<Formula> fs = formulas();
  std::vector<std::size_t> forward(fs.size()), backward(fs.size());
  for (std::size_t i = 0; i < fs.size(); ++i) forward[i] = i, backward[i] = fs.size() - 1 - i;
  // Round two first interns the formula, the negations and subformulas of the list,
  // deepest first, so that every node of the list gets another relative id order.
  std::vector<Formula> before = {ltl::parse("G !o & F g1 & F g2 & F g3")};
  for (auto it = fs.rbegin(); it != fs.rend(); ++it) {
    before.push_back(ltl::mk_not(*it));
    for (Formula k : (*it)->kids) before.push_back(k);
  }
  std::reverse(before.begin(), before.end());
  automata::TranslateOptions plain, state_based, unsimplified;
  state_based.state_based = true;
  unsimplified.simplify = false;
  int round_no = 0;
  for (const auto* options : {&plain, &state_based, &unsimplified}) {
    const std::string p1 = "det" + std::to_string(round_no) + "x_", p2 = "det" + std::to_string(round_no) + "y_";
    ++round_no;
    const std::vector<std::string> first = round(fs, forward, {}, p1, *options);
    const std::vector<std::string> second = round(fs, backward, before, p2, *options);
    for (std::size_t i = 0; i < fs.size(); ++i) {
      INFO("formula " << ltl::to_string(fs[i]) << " (round " << round_no << ")");
      CHECK(first[i] == second[i]);
    }
  }
}

TEST_CASE("formulas: the order of & and | children is structural", "[ltl][formula][determinism]") {
  // Built in opposite orders over fresh names: the same children order, the same text.
  const Formula x1 = ltl::mk_unary(ltl::Op::F, ltl::mk_ap("ord_z"));
  const Formula y1 = ltl::mk_unary(ltl::Op::G, ltl::mk_not(ltl::mk_ap("ord_a")));
  const Formula y2 = ltl::mk_unary(ltl::Op::G, ltl::mk_not(ltl::mk_ap("ord2_a")));
  const Formula x2 = ltl::mk_unary(ltl::Op::F, ltl::mk_ap("ord2_z"));
  CHECK(ltl::to_string(ltl::mk_and(x1, y1)) == without(ltl::to_string(ltl::mk_and(y2, x2)), "2"));
  CHECK(ltl::to_string(ltl::parse("b & !a & c & a")) == "false");
  CHECK(ltl::to_string(ltl::parse("c | !b | a")) == "a | !b | c");  // literals by name
  CHECK(ltl::compare(x1, x1) == 0);
  CHECK((ltl::precedes(x1, y1) != ltl::precedes(y1, x1)));
}
