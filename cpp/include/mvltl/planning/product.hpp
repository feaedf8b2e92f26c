#pragma once
/// \file product.hpp
/// The relaxed product automaton of the paper (Def. 4) with its violation cost (Def. 5),
/// evaluated on demand: nothing is enumerated. An edge (x, q) -> (x', q') exists when the
/// segment x -> x' is collision-free and the NBA has some transition q -> q'; its
/// violation counts every label the segment crosses (docs/planner.md):
///   D_V(L(x), q -> q') + sum over the labels strictly inside the segment of D_V(σ, q' -> q'),
/// i.e. the automaton takes q -> q' on the first letter and then stays in q' (a crossed
/// label with no self-loop on q' makes the edge invalid). The end label L(x') is read by
/// the next edge. With relax = false only edges of violation 0 exist (standard product).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mvltl/automata/buchi.hpp"

namespace mvltl::planning {

/// Violation first, then length (beta absent), or length + beta * violation.
struct Cost {
  int violation = 0;
  double length = 0.0;
  Cost operator+(const Cost& o) const { return {violation + o.violation, length + o.length}; }
};

class Objective {
 public:
  explicit Objective(std::optional<double> beta) : beta_(beta) {}
  bool less(const Cost& a, const Cost& b) const {
    if (beta_) return a.length + *beta_ * a.violation < b.length + *beta_ * b.violation - 1e-12;
    return a.violation != b.violation ? a.violation < b.violation : a.length < b.length - 1e-12;
  }
  /// The scalar reported as "objective": the weighted sum; with lexicographic order, beta = 1000
  /// (display only: the order itself never trades violation for length).
  double scalar(const Cost& c) const { return c.length + (beta_ ? *beta_ : 1000.0) * c.violation; }

 private:
  std::optional<double> beta_;
};

/// Automaton side of the product: the transitions q -> q' of the NBA, each with the guard
/// of all its NBA edges, stored sparsely: memory and every query are
/// linear in the number of distinct transitions, never in |Q|^2. Transitions have ids
/// 0..num_transitions()-1, numbered state by state: those of q are
/// [first_transition(q), first_transition(q + 1)), in the order of successors(q) (the order
/// in which the NBA's edges first name them).
class RelaxedProduct {
 public:
  /// `nba` must be state-based (automata::to_state_based); relax = false: no violation allowed.
  RelaxedProduct(const automata::Buchi& nba, bool relax);

  const automata::Buchi& nba() const { return nba_; }
  int num_states() const { return nba_.num_states(); }
  bool relax() const { return relax_; }
  bool accepting(int q) const { return accepting_[static_cast<std::size_t>(q)]; }
  bool has_transition(int q, int q2) const { return transition(q, q2) >= 0; }
  /// The guard of q -> q' (false without transition). O(log out-degree of q).
  const automata::Guard& guard(int q, int q2) const;
  const std::vector<int>& successors(int q) const { return succ_[static_cast<std::size_t>(q)]; }

  int num_transitions() const { return static_cast<int>(target_.size()); }
  int first_transition(int q) const { return first_[static_cast<std::size_t>(q)]; }
  int target(int t) const { return target_[static_cast<std::size_t>(t)]; }
  const automata::Guard& transition_guard(int t) const { return guards_[static_cast<std::size_t>(t)]; }
  /// The id of q -> q', -1 without transition. O(log out-degree of q).
  int transition(int q, int q2) const;
  /// The id of the self-loop q -> q, -1 without one. O(1).
  int self_loop(int q) const { return self_[static_cast<std::size_t>(q)]; }

  /// D_V(label, q -> q'), -1 without transition.
  int violation(std::uint64_t label, int q, int q2) const;
  /// D_V(label, t) of transition t.
  int transition_violation(std::uint64_t label, int t) const { return transition_guard(t).distance(label); }

  /// Violation of reading the labels strictly inside a segment's trace (all but the first
  /// and the last) while staying in q; -1 when one is read and q has no self-loop.
  int crossing_violation(const std::vector<std::uint64_t>& labels, int q) const;

  /// Violation of a product edge whose segment carries `labels` (the label trace: first =
  /// L(x), last = L(x')); nullopt when the edge is not in the product.
  std::optional<int> edge_violation(const std::vector<std::uint64_t>& labels, int q, int q2) const;

  /// BFS distance (in transitions) from each state to `targets`; -1 when unreachable.
  /// Only transitions q -> q' (q != q') with `usable(q, q')` count; by default all.
  /// O(|Q| + transitions).
  std::vector<int> distances_to(const std::vector<bool>& targets,
                                const std::function<bool(int, int)>& usable = {}) const;
  /// Distance to an accepting state that lies on a cycle (the prefix tree's goal).
  const std::vector<int>& distance_to_acceptance() const { return dist_accept_; }

 private:
  automata::Buchi nba_;
  bool relax_;
  std::vector<int> first_;               // per state, its first transition id (|Q| + 1 entries)
  std::vector<int> target_;              // per transition, q'
  std::vector<automata::Guard> guards_;  // per transition, the union of its edges' guards
  std::vector<int> by_target_;           // per state's range, its transition ids sorted by q'
  std::vector<int> self_;                // per state, its self-loop's id or -1
  std::vector<std::vector<int>> succ_;
  std::vector<bool> accepting_;
  std::vector<int> dist_accept_;
};

}  // namespace mvltl::planning
