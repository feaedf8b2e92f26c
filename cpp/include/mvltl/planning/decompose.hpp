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

/// Path length up to which a segment can be a hop (is_hop): well under a goal ball's radius
/// and a control step's travel, so the robot is where the segment ends when it starts.
inline constexpr double kHopLength = 0.05;

/// What the hop rule reads of one segment.
struct HopFacts {
  std::string part;                     ///< "prefix" or "suffix"
  double length = 0.0;                  ///< the path length of its waypoints
  std::vector<std::string> goal_label;  ///< the APs of its goal label, in any order
};

/// Whether a segment is a hop: the automaton moves on (q -> q_next) while the robot stays
/// where the segment before it (`before`; nullptr for the plan's first) ended, with the same
/// goal label, e.g. the planner's stay-put edge after arriving in a region. A hop is at most
/// kHopLength long, is neither the plan's first segment nor its suffix's first (which two
/// segments hand over to), and follows a segment with the same goal label. No policy is
/// trained for a hop: the segment before it asks for the hop's transition too. This is the
/// rule decompose() leaves to the learner: segments of zero length it merges itself.
bool is_hop(const HopFacts& segment, const HopFacts* before);

/// is_hop for plan.segments[index] (false for an index out of range).
bool is_hop(const Plan& plan, std::size_t index);

}  // namespace mvltl::planning
