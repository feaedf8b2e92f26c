#pragma once
/// \file decompose.hpp
/// Optimal decomposition (Sec. IV-B, eq. 4-5): the lasso path is cut where its automaton
/// state changes; each piece is a reach-avoid segment toward the piece's last node.
#include <string>
#include <vector>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/planning/plan.hpp"

namespace mvltl::planning {

/// Fills plan.segments from plan.prefix / plan.suffix. Segments never have zero length:
/// a transition taken in place (an instantly violated guard) is merged into the next
/// segment. `cost_to_go` is the remaining path length to the segment's destination.
void decompose(Plan& plan, const automata::Buchi& nba);

}  // namespace mvltl::planning
