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
/// Guards are compared semantically (Guard::equivalent). Preserves state-basedness.
Buchi merge_bisimilar_states(const Buchi& a);

/// Direct-simulation reduction (Dill, Hu & Wong 1991; Somenzi & Bloem 2000): q simulates p
/// when every edge of p is matched, letter by letter, by an edge of q that is at least as
/// accepting and leads to a state simulating p's target. States simulating each other are
/// merged and edges to a simulated state are dropped when a sibling edge offers the same
/// letters to a simulating one. O(n^2 · edges) per round; skipped above `max_states`.
Buchi reduce_direct_simulation(const Buchi& a, int max_states = 512);

/// Cosimulation (reverse simulation) quotient: q cosimulates p when q is initial if p is, and
/// every edge r -a-> p is matched by an edge r' -a-> q, at least as accepting, from a state r'
/// cosimulating r (Somenzi & Bloem 2000; Spot's `reduce_cosimulation`). States with the same
/// pasts in this sense are merged, keeping the edges of all of them, except the incoming "little
/// brothers": an edge into a class is dropped when the other edges into it that come, with at
/// least its marks, from classes strictly cosimulating its source offer all its letters.
/// Skipped above `max_states`.
Buchi reduce_cosimulation(const Buchi& a, int max_states = 512);

/// Drops from a non-accepting edge the letters that an accepting edge to the same
/// destination already offers (those runs can always take the accepting edge instead).
Buchi drop_dominated_edges(const Buchi& a);

/// Classic NBA with accepting states: state (q, b) remembers whether the edge that
/// entered it was accepting; then reduced. Identity on automata that are already state-based.
Buchi to_state_based(const Buchi& a);

/// All reductions above (direct simulation, then cosimulation), until the size stops changing.
Buchi reduce(const Buchi& a);

/// The same automaton with every edge between two SCCs made accepting (`accepting`) or not: such
/// an edge lies on no cycle, so no run's acceptance changes. Marks chosen this way can let the
/// simulations merge more (a state whose loop accepts and its transient copy).
Buchi mark_transient_edges(const Buchi& a, bool accepting);

}  // namespace mvltl::automata
