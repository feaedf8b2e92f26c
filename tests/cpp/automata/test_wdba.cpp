// Minimal weak deterministic automata for obligations (automata/wdba.hpp) and the product
// emptiness check behind its equivalence test.
#include "mvltl/automata/wdba.hpp"

#include <catch2/catch.hpp>

#include <optional>
#include <string>

#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/formula.hpp"
#include "mvltl/ltl/parser.hpp"

using namespace mvltl;
using automata::Buchi;
using automata::TranslateOptions;

namespace {

Buchi tr(const std::string& f, bool minimize = true, bool reduce = true) {
  TranslateOptions o;
  o.minimize_obligations = minimize;
  o.reduce = reduce;
  return automata::translate(f, o);
}

Buchi negation(const std::string& f) { return tr("!(" + f + ")"); }

}  // namespace

TEST_CASE("intersection_empty decides emptiness of products", "[automata][wdba]") {
  CHECK(*automata::intersection_empty(tr("G a"), tr("F !a")));
  CHECK_FALSE(*automata::intersection_empty(tr("G a"), tr("F a")));
  CHECK(*automata::intersection_empty(tr("G F a"), tr("F G !a")));
  CHECK_FALSE(*automata::intersection_empty(tr("G F a"), tr("G F b")));
  // Both acceptance conditions must be met in one SCC, not just somewhere.
  CHECK(*automata::intersection_empty(tr("F G a"), tr("G F !a")));
  // The cap is reported, not guessed.
  CHECK_FALSE(automata::intersection_empty(tr("F a & F b"), tr("G F b"), 1).has_value());
}

TEST_CASE("minimize_obligation: the minimal WDBA of obligations, nothing for the others", "[automata][wdba]") {
  SECTION("a guarantee property built redundantly shrinks to its two states") {
    const std::string f = "F a | F (a & X b) | F (a & b)";
    const Buchi raw = tr(f, false, false);
    const auto w = automata::minimize_obligation(raw, negation(f));
    REQUIRE(w.has_value());
    CHECK(w->num_states() == 2);
    CHECK(w->num_states() <= raw.num_states());
  }
  SECTION("a hidden tautology becomes one state") {
    // G q W !q is true (either q forever or eventually !q): the whole formula is.
    const std::string f = "p W F((G q) W !q)";
    CHECK(tr(f, false).num_states() > 1);
    CHECK(tr(f).num_states() == 1);
  }
  SECTION("recurrence and persistence properties are not obligations") {
    for (const std::string f : {"G F a", "F G a", "G F a & G F b", "G (a -> F b)"})
      CHECK_FALSE(automata::minimize_obligation(tr(f, false), negation(f)).has_value());
  }
  SECTION("wdba_candidate: exact on obligations without the negation") {
    for (const char* f : {"F a & F b", "G a | F b", "(a U b) & G(c | X d)", "G a U b"}) {
      INFO(f);
      const auto w = automata::wdba_candidate(tr(f, false));
      REQUIRE(w.has_value());
      CHECK(automata::intersection_empty(*w, negation(f)) == std::optional<bool>(true));  // L(W) ⊆ L(f)
    }
  }
  SECTION("limits are honoured") {
    automata::WdbaLimits tiny;
    tiny.max_states = 1;
    CHECK_FALSE(automata::minimize_obligation(tr("F a & F b", false), negation("F a & F b"), tiny).has_value());
  }
}

TEST_CASE("translate: obligations reach the canonical minimal WDBA size", "[automata][wdba][translate]") {
  // Spot 2.13's sizes (spot.translate(f, "BA"); the first three are its minimal WDBA's too).
  CHECK(tr("F a & F b").num_states() == 4);
  CHECK(tr("a U b").num_states() == 2);
  CHECK(tr("G a | F b").num_states() == 3);
  // Its minimal WDBA has 8 states: the tableau's 5 are kept.
  CHECK(tr("(F a & G b) | (F c & G d)").num_states() == 5);
}
