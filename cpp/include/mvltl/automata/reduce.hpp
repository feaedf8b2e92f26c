#pragma once
/// \file reduce.hpp
/// Language-preserving automaton reductions. Each returns a new automaton.
#include "mvltl/automata/buchi.hpp"

namespace mvltl::automata {

/// Keeps only states reachable from the initial state that can still reach an accepting
/// cycle (an SCC with an accepting edge inside). The empty language gives one state, no edge.
Buchi remove_useless_states(const Buchi& a);

/// Merges states with equal futures: the coarsest partition where equivalent states have,
/// for every (class of destination, accepting flag), semantically equal guards.
/// Guards are compared in Blake canonical form. Preserves state-basedness.
Buchi merge_bisimilar_states(const Buchi& a);

/// Drops from a non-accepting edge the letters that an accepting edge to the same
/// destination already offers (those runs can always take the accepting edge instead).
Buchi drop_dominated_edges(const Buchi& a);

/// Classic NBA with accepting states: state (q, b) remembers whether the edge that
/// entered it was accepting; then reduced. Identity on automata that are already state-based.
Buchi to_state_based(const Buchi& a);

/// All reductions above, in order, until the size stops changing.
Buchi reduce(const Buchi& a);

}  // namespace mvltl::automata
