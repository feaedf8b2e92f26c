#pragma once
// Private to automata/: direct simulation on an edge list with explicit acceptance marks, the
// one greatest-fixpoint routine behind reduce_direct_simulation (Büchi automata: one mark,
// "accepting") and reduce_generalized (one mark per acceptance set).
#include <cstdint>
#include <vector>

#include "mvltl/automata/guard.hpp"

namespace mvltl::automata::detail {

using Marks = std::uint64_t;

struct MarkedEdge {
  int dst;
  Guard guard;
  Marks marks;  // the acceptance sets this edge visits
};
using MarkedEdges = std::vector<std::vector<MarkedEdge>>;  // per source state

/// Above this many edges the simulations are skipped: a round costs about edges^2 guard checks.
constexpr std::size_t kMaxSimulationEdges = 1500;
inline bool too_big_to_simulate(const MarkedEdges& edges) {
  std::size_t m = 0;
  for (const auto& out : edges) m += out.size();
  return m > kMaxSimulationEdges;
}

/// sim[p][q] != 0 when q directly simulates p: for every edge p -a-> p' with marks m there are
/// edges q -a-> q' with marks ⊇ m, q' simulating p', covering a letter by letter (Dill, Hu &
/// Wong 1991; Somenzi & Bloem 2000). The greatest fixpoint, from "everything" down.
/// O(n^2 · edges) per round. `start`, when given, is an upper bound of the relation (pairs
/// known not to be in it are 0), e.g. "q is initial if p is" for cosimulation.
std::vector<std::vector<char>> direct_simulation(const MarkedEdges& edges,
                                                 std::vector<std::vector<char>> start = {});

/// The representative of each state's class of mutual simulation: its smallest member.
std::vector<int> simulation_classes(const std::vector<std::vector<char>>& sim);

/// Is edge `e` of `out` a "little brother": siblings offer all its letters (together, letter by
/// letter), each with at least its marks, to states strictly simulating its target? Then e can
/// be dropped: a run taking it on a letter can take such a sibling instead, and since each
/// replacement moves to a strictly greater state, dropping all of them at once is sound.
bool little_brother(const std::vector<MarkedEdge>& out, std::size_t e, const std::vector<std::vector<char>>& sim);

}  // namespace mvltl::automata::detail
