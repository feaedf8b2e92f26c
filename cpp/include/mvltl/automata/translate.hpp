#pragma once
/// \file translate.hpp
/// LTL → Büchi translation, our own (docs/translator.md explains the construction).
///
/// 1. Simplify (ltl/simplify.hpp): most of the size comes from here (`GF(a & F b)` →
///    `GF a & GF b`, suspension of GF/FG subformulas).
/// 2. Tableau à la Couvreur (1999): a state is a formula (the conjunction of the
///    obligations for the future); a state's expansion is a disjunction of terms
///    (guard, next state, acceptance), one acceptance set per eventuality (U, F, M),
///    fulfilled on a transition unless the eventuality is postponed there. Terms with the
///    same next state are merged when one dominates the other; the acceptance of a
///    merged term is kept as a guard per set ("fulfilled when the letter satisfies c"),
///    which is what keeps `GF g1 & ... & GF gN` at one state and one term (no 2^N). A term
///    is absorbed on the letters where a term with a subset of its next-state conjuncts and at
///    least its acceptance applies (x | (x & y) = x, what Spot's BDDs do implicitly).
/// 3. Degeneralisation to one acceptance set, per SCC, only on the sets an SCC needs,
///    skipping levels when a letter fulfils several sets at once; in the sets' order, in the
///    reverse one (and, for 3-4 sets and small automata, their rotations), the smallest
///    reduced result kept.
/// 4. Reductions: the generalised automaton is quotiented by iterated direct simulation and
///    cosimulation before step 3;
///    then dead/unreachable states removed, edges merged, dominated edges dropped, states with
///    equal futures merged (bisimulation quotient), direct simulation again; for obligations
///    the minimal weak deterministic automaton replaces the result when it is smaller (checked
///    against the negation's automaton unless the formula is a syntactic obligation); for
///    GF(guarantee), the minimal WDBA of F(guarantee) with its accepting edges redirected,
///    when smaller (a deterministic automaton).
/// Cost: linear in the output automaton on the formulas of this project; exponential in
/// the worst case, as every LTL translation.
#include <functional>
#include <stdexcept>
#include <string>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/ltl/formula.hpp"

namespace mvltl::automata {

/// A translation stopped by its budget (TranslateOptions::max_states, max_edges, time_limit).
/// `limit()` is the option's name; the message names the limit, its value and the stage.
class TranslationLimit : public std::runtime_error {
 public:
  TranslationLimit(std::string limit, const std::string& message)
      : std::runtime_error(message), limit_(std::move(limit)) {}
  const std::string& limit() const { return limit_; }

 private:
  std::string limit_;
};

struct TranslateOptions {
  bool simplify = true;      ///< rewrite the formula first (ltl::simplify)
  bool state_based = false;  ///< return a classic NBA with accepting states (split by to_state_based)
  bool reduce = true;        ///< run the post-translation reductions
  /// With `reduce`: for obligations, the minimal weak deterministic automaton when it is
  /// smaller (automata/wdba.hpp; costs one more translation, of the negation, for the check).
  bool minimize_obligations = true;
  /// Budget (0: no limit). Translation stops with TranslationLimit as soon as the generalised
  /// automaton, the degeneralised one or the state-based one has more than `max_states` states
  /// or more than `max_edges` edges (tableau terms of one expansion count as edges), or when it
  /// has run `time_limit` seconds. The size limits are deterministic (the same formula fails
  /// or succeeds everywhere); the time limit is off by default for that reason. The defaults
  /// are far above what the planner can use (its cost grows with the automaton) and stop
  /// `F a0 & ... & F a13` (2^14 states, 3^14 edges) after about 200 MB instead of 3.4 GB.
  /// The WDBA attempt (minimize_obligations) translates the negation under the same budget and
  /// is skipped, not failed, when that one runs out.
  int max_states = 20000;
  long max_edges = 200000;
  double time_limit = 0;
  /// Polled with the time limit (often: as edges are built and inside large guard
  /// operations); when it returns true the translation stops with TranslationLimit
  /// ("interrupted"). The Python bindings poll Ctrl-C with it.
  std::function<bool()> stop;
};

Buchi translate(ltl::Formula f, const TranslateOptions& options = {});
/// Parses (ltl::parse, throwing ltl::ParseError) and translates.
Buchi translate(const std::string& formula, const TranslateOptions& options = {});

}  // namespace mvltl::automata
