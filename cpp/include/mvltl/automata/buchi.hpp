#pragma once
/// \file buchi.hpp
/// The Büchi automaton data type. Acceptance is on transitions, as in Spot's "BA" output:
/// a run is accepting when it takes accepting edges infinitely often. A classic
/// state-based NBA (accepting states F) is the special case where every edge leaving a
/// state of F is accepting and no other edge is (`is_state_based()`); algorithms here
/// accept both. Edges with the same (src, dst, accepting) are merged into one guard.
#include <string>
#include <vector>

#include "mvltl/automata/guard.hpp"

namespace mvltl::automata {

using State = int;

struct Edge {
  State src = 0;
  State dst = 0;
  Guard guard;
  bool accepting = false;
};

class Buchi {
 public:
  Buchi() = default;
  Buchi(std::vector<std::string> aps, int num_states, State initial);

  const std::vector<std::string>& aps() const { return aps_; }
  int num_states() const { return num_states_; }
  State initial() const { return initial_; }
  const std::vector<Edge>& edges() const { return edges_; }
  /// Indices into edges() of the edges leaving q.
  const std::vector<int>& out(State q) const { return out_[static_cast<std::size_t>(q)]; }
  std::size_t num_edges() const { return edges_.size(); }

  /// Index of an AP name, -1 if the automaton does not mention it.
  int ap_index(const std::string& name) const;
  /// The letter (bitset over aps()) of a set of names; unknown names are ignored.
  Letter letter(const std::vector<std::string>& true_aps) const;

  /// True when acceptance can be read on states (see the file comment).
  bool is_state_based() const;
  /// States all of whose (at least one) outgoing edges are accepting: F when is_state_based().
  std::vector<State> accepting_states() const;

  /// The formula or source this automaton came from (informative, written to HOA `name:`).
  const std::string& name() const { return name_; }
  void set_name(std::string n) { name_ = std::move(n); }

  // Upkeep (Spot's "data apart from algorithms": only edits that keep the invariant).
  /// Adds `guard` to the edge (src, dst, accepting), creating it if needed; false guards are dropped.
  void add_edge(State src, State dst, const Guard& guard, bool accepting);
  State add_state();

 private:
  std::vector<std::string> aps_;
  int num_states_ = 0;
  State initial_ = 0;
  std::vector<Edge> edges_;
  std::vector<std::vector<int>> out_;
  std::string name_;
};

}  // namespace mvltl::automata
