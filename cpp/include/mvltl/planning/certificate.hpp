#pragma once
/// \file certificate.hpp
/// Evidence that a plan's violation is minimal (docs/planner.md, "Certificate").
///
/// **Lower bound.** The free space is decomposed into cells (free_space.hpp); a cell not
/// proven blocked counts as passable, with every label it may carry. Same-label cells that
/// touch form *zones*; a continuous collision-free path visits a sequence of touching zones
/// and reads each zone's label at least once per visit (the planner reads the label of every
/// node and every label its segments cross). The cheapest lasso of the product of the zone
/// graph with the automaton, reading each letter on any transition at the cost D_V, is
/// therefore at most the violation of any plan: a true lower bound.
///
/// **Witness.** Cells proven free, joined centre to centre through shared faces (segments
/// inside closed free cells, at most one step long), form a roadmap whose edges are real
/// product edges; the cheapest lasso of the roadmap times the automaton, with the planner's
/// exact edge violation, is a plan. The planner seeds its trees with it and never returns
/// anything worse.
#include <functional>
#include <optional>
#include <vector>

#include "mvltl/geometry/collision_checker.hpp"
#include "mvltl/geometry/labels.hpp"
#include "mvltl/planning/free_space.hpp"
#include "mvltl/planning/plan.hpp"
#include "mvltl/planning/product.hpp"

namespace mvltl::planning {

/// The least violation over the zone abstraction. `violation` is nullopt when not even the
/// abstraction has an accepting lasso from `start` (then no plan exists: e.g. relax = false
/// on an infeasible task); `computed` is false when the start lies in no passable cell
/// (rounding at an obstacle's surface), and then nothing is claimed.
struct ViolationBound {
  bool computed = false;
  std::optional<int> violation;
  std::size_t zones = 0;
  /// Where the cheapest abstract lasso accepts (zone, automaton state); -1 without one.
  int accepting_zone = -1, accepting_state = -1;
  /// The zone of each (passable cell, letter it may carry); -1 for an impossible pair.
  int zone_of(int cell, std::uint64_t letter) const;

  // (cell, letter) nodes, numbered cell by cell: cell i owns [first[i], first[i + 1]).
  std::vector<std::size_t> first;
  std::vector<std::uint64_t> letter;
  std::vector<int> zone;
};
ViolationBound violation_lower_bound(const FreeSpace& space, const RelaxedProduct& product,
                                     const geometry::Labeler& labeler, const geometry::Point& start);

/// A lasso plan along the free-cell roadmap (positions, automaton states, labels), the
/// cheapest by `objective` (lasso objective prefix + suffix_weight * suffix); empty when the
/// roadmap holds none.
struct WitnessPath {
  std::vector<PathNode> prefix;  ///< from the start; its last node is suffix.front()
  std::vector<PathNode> suffix;  ///< cycle back to prefix.back(); size 1: stay put
  Cost cost;
  bool found() const { return !prefix.empty(); }
};
/// With a computed `bound`, accepting nodes in its accepting zone and state are tried first,
/// and a lasso of its violation ends the search. `stop` is polled as the roadmap is built and
/// searched (every 1024 steps); true ends it with DecompositionStopped (the planner's time limit).
WitnessPath witness_lasso(const FreeSpace& space, const RelaxedProduct& product, const geometry::Labeler& labeler,
                          const geometry::CollisionChecker& checker, const geometry::Point& start, double step,
                          const Objective& objective, double suffix_weight, const ViolationBound& bound,
                          const std::function<bool()>& stop = {});

}  // namespace mvltl::planning
