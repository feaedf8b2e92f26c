#pragma once
/// \file plan.hpp
/// The result of minimum-violation planning: a lasso path in the relaxed product
/// (prefix, then a suffix cycle repeated forever), its costs and its reach-avoid segments.
/// Plain data; the JSON form (plan_json.hpp, DESIGN.md "Plan") mirrors it field by field.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mvltl/geometry/shape.hpp"

namespace mvltl::planning {

using geometry::Point;

/// One node of the lasso: position, automaton state (of the state-based NBA the planner
/// used), and the label L_X(x) as a bitset over Plan::aps.
struct PathNode {
  Point x;
  int q = 0;
  std::uint64_t label = 0;
};

/// A transition of the automaton run that violates its guard (Def. 5): it reads `label`
/// while the guard `required` holds only for letters at Hamming distance `cost`.
struct ViolationStep {
  std::string part;          ///< "prefix" or "suffix"
  int edge = 0;              ///< index of the path edge (into the part's nodes: node[edge] -> node[edge+1])
  int q = 0, q_next = 0;
  std::string required;      ///< the guard of q -> q_next, Spot syntax
  std::uint64_t label = 0;   ///< the letter read
  int cost = 0;
  int segment = -1;          ///< index into Plan::segments, set by decompose() (-1: none)
};

/// A reach-avoid sub-task (eq. 4-5): a maximal run of path nodes with the same automaton
/// state; the robot must follow `waypoints` to the last one while avoiding obstacles.
struct Segment {
  int index = 0;
  std::string part;                  ///< "prefix" or "suffix"
  int q = 0, q_next = 0;             ///< automaton state during the segment, and after it
  std::string goal;                  ///< APs true at the segment's end (e.g. "g1"), "" if none
  std::uint64_t goal_label = 0;
  std::vector<Point> waypoints;      ///< from the segment's first node to its destination
  std::vector<double> cost_to_go;    ///< remaining path length from each waypoint (Dist of Sec. IV-C)
  int violation = 0;                 ///< violation paid on the segment's transitions
};

struct PlanStats {
  std::int64_t iterations = 0;       ///< prefix + suffix iterations done
  std::int64_t prefix_iterations = 0;
  std::int64_t suffix_iterations = 0;
  std::size_t nodes = 0;             ///< product nodes in all trees
  double time_s = 0.0;
  std::optional<double> first_solution_s;          ///< when the first complete lasso was found
  std::optional<std::int64_t> first_solution_iteration;
  /// When the first lasso of violation 0 was found (none on an infeasible task).
  std::optional<double> first_feasible_s;
  std::optional<std::int64_t> first_feasible_iteration;
};

/// Evidence that the plan's violation is minimal (certificate.hpp, docs/planner.md).
struct Certificate {
  bool computed = false;            ///< false: certify off, stopped, or the start lies in no passable cell
  /// The time limit (or a stop) ended a decomposition: the bound (then computed is false) or
  /// the witness (then there is none).
  bool stopped = false;
  std::optional<int> lower_bound;   ///< no plan can violate less; nullopt (computed): no plan exists
  /// Violation of the roadmap witness plan; nullopt: not needed (the trees met the bound
  /// alone) or none found.
  std::optional<int> witness;
  double resolution = 0.0;          ///< smallest cell side of the decompositions
  std::size_t cells = 0;            ///< leaf cells of the lower bound's decomposition
  std::size_t zones = 0;            ///< same-label zones of the abstraction
  std::size_t witness_cells = 0;    ///< leaf cells of the witness's decomposition (0: none made)
  double bound_time_s = 0.0;        ///< the lower bound alone (its decomposition and search)
  double time_s = 0.0;              ///< decompositions and searches, the witness's included
};

// ---- Provenance (kept apart from the planner's output fields below) --------------
/// What a plan was made for: filled by the front ends that plan from a spec (mvplan, the
/// Python binding) with provenance_for (plan_json.hpp), written as the plan JSON's
/// "provenance" object, and compared by the consumers of a plan (mvltl train / run / plot)
/// with the spec they are given (docs/formats.md, "provenance").
struct Provenance {
  std::string spec;             ///< the spec's source name (file path as given)
  std::string world;            ///< spec::world_fingerprint of the spec planned in
  std::string task;             ///< the formula planned for (after --task / --nba)
  std::string task_from;        ///< "spec" (its task:), "task" (an override) or "automaton" (a HOA file)
  double robot_radius = 0.0;    ///< the robot radius planned for (the spec's, plus any clearance)
};

struct Plan {
  bool found = false;                ///< false: no plan (e.g. --no-relax on an infeasible task)
  std::string formula;
  std::vector<std::string> aps;      ///< bit i of a label = aps[i]
  bool feasible = false;             ///< found and total violation == 0
  int violation_prefix = 0, violation_suffix = 0;
  std::vector<ViolationStep> violation_steps;
  double prefix_length = 0.0, suffix_length = 0.0;
  double objective = 0.0;            ///< the scalar the planner minimised (see Objective)
  std::vector<PathNode> prefix;      ///< starts at the start; its last node is suffix.front()
  std::vector<PathNode> suffix;      ///< a cycle: suffix.back() == suffix.front() (x and q); size 1 = stay
  std::vector<Segment> segments;
  PlanStats stats;
  std::string automaton_hoa;         ///< the state-based NBA the q indices refer to
  Certificate certificate;
  /// Provenance group (not set by plan_tlrrt; see Provenance): absent in the JSON when unset.
  std::optional<Provenance> provenance;
  int violation_total() const { return violation_prefix + violation_suffix; }
  /// Found, and its violation equals the certificate's lower bound: provably minimal.
  bool minimal() const {
    return found && certificate.lower_bound && violation_total() == *certificate.lower_bound;
  }
};

}  // namespace mvltl::planning
