#pragma once
// Private to automata/: the transition-based generalised Büchi automaton that the tableau of
// translate.cpp builds (states are formulas, one acceptance set per eventuality), and its
// reduction by direct simulation before degeneralisation.
#include <utility>
#include <vector>

#include "mvltl/automata/guard.hpp"
#include "mvltl/ltl/formula.hpp"

namespace mvltl::automata::detail {

struct GEdge {
  int dst;
  Guard guard;
  std::vector<std::pair<int, Guard>> acc;  // (set, letters fulfilling it); absent: all of guard
};

struct Generalized {
  std::vector<ltl::Formula> states;  // state 0 is initial
  std::vector<std::vector<GEdge>> edges;
  int num_sets = 0;
};

/// Iterated quotients of `g` (Spot's reduce_iterated), at most 4 rounds, until a round changes
/// nothing: acceptance sets removed from transitions outside accepting SCCs (they cannot matter
/// there) and states that reach no accepting SCC removed; then the quotient by mutual direct
/// simulation (a run of p is matched step by step by a run of q on the same letters, with at
/// least the same acceptance sets on every transition), "little brother" edges dropped; then
/// the quotient by mutual cosimulation (the same on the reversed automaton, from "q is initial
/// if p is"), keeping the edges of all members less the incoming little brothers. The language
/// is unchanged (docs/translator.md, sections 2 and 4). Reducing here, before degeneralisation,
/// shrinks the Büchi automaton more than reducing it afterwards: each generalised state merged
/// saves one state per degeneralisation level.
/// Left as it is when it has more than `max_states` states or more than 64 sets.
Generalized reduce_generalized(const Generalized& g, int max_states = 512);

}  // namespace mvltl::automata::detail
