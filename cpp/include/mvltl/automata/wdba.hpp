#pragma once
/// \file wdba.hpp
/// Minimal weak deterministic Büchi automata for obligation properties (Dax, Eisinger &
/// Klaedtke 2007; Löding 2001), as Spot's `minimize_obligation`. Obligations (Boolean
/// combinations of safety and guarantee properties: most "reach these, avoid those" tasks)
/// have a canonical minimal WDBA, often smaller than any automaton the tableau builds.
#include <optional>

#include "mvltl/automata/buchi.hpp"

namespace mvltl::automata {

struct WdbaLimits {
  int max_states = 256;       ///< of the subset construction
  int max_regions = 256;      ///< letter classes split per subset
  long max_splits = 20000;    ///< guard intersections of the whole subset construction
  long max_product = 50000;   ///< product states of one emptiness check (past it: no WDBA)
};

/// The minimal WDBA of L(a), as a transition-based Büchi automaton (edges leaving accepting
/// states accept), when L(a) is an obligation; std::nullopt when it is not, or when a limit
/// was hit. `negation` must accept exactly the complement of L(a): the candidate is checked
/// against both (L(a) ⊆ L(W) and L(W) ∩ L(negation) = ∅), so a result is always equivalent.
std::optional<Buchi> minimize_obligation(const Buchi& a, const Buchi& negation, const WdbaLimits& limits = {});

/// The first half of minimize_obligation, without the complement: the minimal WDBA W built
/// from a (subset construction, SCC acceptance, DFA minimisation), with L(a) ⊆ L(W) checked (W is
/// deterministic, so its complement is free); std::nullopt when that fails or a limit was hit.
/// L(W) = L(a) holds when L(a) is an obligation (Dax, Eisinger & Klaedtke 2007), e.g. when the
/// formula is a syntactic obligation (ltl::Node::obligation); otherwise L(W) may be larger and
/// `intersection_empty(W, negation)` decides. Building W first lets the translator skip the
/// negation's automaton, often far larger than a's, when W is no smaller than a anyway.
std::optional<Buchi> wdba_candidate(const Buchi& a, const WdbaLimits& limits = {});

/// Is L(a) ∩ L(b) empty? Product of two transition-based Büchi automata; an SCC of the
/// reachable product with an edge accepting in a and one accepting in b is a witness.
/// std::nullopt when the product exceeds `max_product` states.
std::optional<bool> intersection_empty(const Buchi& a, const Buchi& b, long max_product = 50000);

}  // namespace mvltl::automata
