#pragma once
/// \file simplify.hpp
/// Negation normal form and the rewriting simplifications applied before translation.
///
/// The rules are Spot's basic rules (tl/simplify) and LTL3BA's suspension rules, stated
/// with the syntactic classes of formula.hpp: an *eventual* formula e satisfies e = F e,
/// a *universal* u satisfies u = G u, a *suspendable* s is both (formula.cpp: a R e is
/// eventual and a U u universal whatever a is). Among them:
///   F e = e, G u = u, X s = s, a U e = e, a R u = u,
///   F a | F b = F(a | b), G a & G b = G(a & b), X a & X b = X(a & b), X a | X b = X(a | b),
///   G F(a & e) = G F a & G e, F G(a | u) = F G a | F u, F(a & s) = F a & s, G(a | s) = G a | s,
///   a U (a U b) = a U b, (a U b) U b = a U b, a R (a R b) = a R b, (a R b) R b = a R b,
///   a U (b | G a) = a W (b | G a) = a W b, a R (b & F a) = a M (b & F a) = a M b,
///   a U G a = a W G a = G a, a R F a = a M F a = F a,
///   (a U c) & (b U c) = (a & b) U c, (a R c) | (b R c) = (a | b) R c, ...
/// plus removal of conjuncts/disjuncts that are syntactically implied (implies() below).
/// Every rule is an equivalence; tests/python/test_simplify.py checks each on random words.
#include "mvltl/ltl/formula.hpp"

namespace mvltl::ltl {

/// Pushes negations to the APs and removes ->, <->, xor. Linear except for nested
/// <-> / xor, which double per nesting level (as in every NNF).
Formula nnf(Formula f);

/// NNF + the rewriting rules above, to a fixpoint. Memoised; safe from several threads.
Formula simplify(Formula f);

/// simplify() for the tableau's next states: the same rules, except that a conjunct holding
/// an eventuality (U, F, M) is kept even when another conjunct implies it, unless a
/// conjunct G(... & c & ...) re-checks it every step. Dropping it would lose the
/// acceptance tracking of its promise: F!c & (Ga R XF!c) is equivalent to Ga R XF!c, yet
/// a tableau state for the latter regenerates F!c forever without ever fulfilling it.
Formula simplify_state(Formula f);

/// Sound, incomplete syntactic implication (Somenzi & Bloem 2000, Spot's `syntactic_implication`):
/// true means every word satisfying `a` satisfies `b`. Both arguments must be in NNF.
bool implies(Formula a, Formula b);

/// While an object of this class lives, simplify() and simplify_state() on this thread leave
/// `a W e` (e eventual) as it is instead of rewriting it to `G a | e` (session 9). Both forms are
/// equivalent and neither gives the smaller automaton every time (`p2 W FG p3`: 3 states as it
/// is, 4 as `G p2 | FG p3`; `p3 | ((p0 | p1) W F p3)`: 9 as it is, 6 as `G(p0 | p1) | F p3`),
/// so automata::translate tries both where they differ. Nests; results are cached per variant.
class KeepEventualWeakUntil {
 public:
  KeepEventualWeakUntil();
  ~KeepEventualWeakUntil();
  KeepEventualWeakUntil(const KeepEventualWeakUntil&) = delete;
  KeepEventualWeakUntil& operator=(const KeepEventualWeakUntil&) = delete;

 private:
  bool saved_;
};

}  // namespace mvltl::ltl
