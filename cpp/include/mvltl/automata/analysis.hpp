#pragma once
/// \file analysis.hpp
/// Queries on an automaton: lasso acceptance, SCCs, distances to acceptance, violation.
#include <vector>

#include "mvltl/automata/buchi.hpp"

namespace mvltl::automata {

/// Strongly connected components (Tarjan, iterative). comp[q] in [0, count);
/// components are numbered in reverse topological order (sinks first).
struct Sccs {
  std::vector<int> comp;
  int count = 0;
};
Sccs strongly_connected_components(const Buchi& a);
/// The same on a plain graph: `succ[v]` lists v's successors; roots are 0, 1, ..., n-1.
Sccs strongly_connected_components(const std::vector<std::vector<int>>& succ);

/// Does the automaton accept the lasso word prefix · cycle^ω? `cycle` must be non-empty.
/// O(|A| · (|prefix| + |cycle|)).
bool accepts_lasso(const Buchi& a, const std::vector<Letter>& prefix, const std::vector<Letter>& cycle);

/// For each state: the fewest transitions needed to reach the source of an accepting edge
/// that lies on a cycle (0 for such a source); -1 when none is reachable. The planner's
/// biased sampling steers toward lower values (TL-RRT*, Sec. IV-B).
std::vector<int> distance_to_acceptance(const Buchi& a);

/// States from which some accepting lasso exists (non-empty language from q).
std::vector<bool> has_accepting_lasso(const Buchi& a);

/// D_V(σ, q → q'): min over the edges q → q' of the guard's violation distance;
/// -1 when there is no edge q → q'. (Def. 5 of the paper.)
int violation(const Buchi& a, Letter sigma, State q, State q2);

}  // namespace mvltl::automata
