#include "mvltl/planning/product.hpp"

#include <algorithm>
#include <deque>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "mvltl/automata/analysis.hpp"

namespace mvltl::planning {

RelaxedProduct::RelaxedProduct(const automata::Buchi& nba, bool relax)
    : nba_(nba), relax_(relax), succ_(static_cast<std::size_t>(nba.num_states())),
      accepting_(static_cast<std::size_t>(nba.num_states()), false) {
  if (!nba.is_state_based()) throw std::invalid_argument("RelaxedProduct needs a state-based automaton");
  const auto n = static_cast<std::size_t>(nba.num_states());
  // Transitions of each state in the order the edges first name them (successors(q)), their
  // guards the union of those edges' guards.
  std::vector<std::vector<std::pair<int, automata::Guard>>> out(n);
  std::unordered_map<std::uint64_t, std::size_t> slot;  // (q, q') -> index in out[q]
  slot.reserve(nba.edges().size());
  for (const automata::Edge& e : nba.edges()) {
    const std::uint64_t key = static_cast<std::uint64_t>(e.src) << 32 | static_cast<std::uint32_t>(e.dst);
    auto& row = out[static_cast<std::size_t>(e.src)];
    const auto [it, fresh] = slot.emplace(key, row.size());
    if (fresh) row.emplace_back(e.dst, automata::Guard());
    auto& g = row[it->second].second;
    g = g | e.guard;
  }
  first_.assign(n + 1, 0);
  self_.assign(n, -1);
  for (std::size_t q = 0; q < n; ++q) {
    for (auto& [q2, g] : out[q]) {
      if (g.is_false()) continue;  // an edge labelled false: no transition (as before)
      if (q2 == static_cast<int>(q)) self_[q] = static_cast<int>(target_.size());
      succ_[q].push_back(q2);
      target_.push_back(q2);
      guards_.push_back(std::move(g));
    }
    first_[q + 1] = static_cast<int>(target_.size());
    std::vector<std::pair<int, automata::Guard>>().swap(out[q]);
  }
  by_target_.resize(target_.size());
  for (std::size_t q = 0; q < n; ++q) {
    const auto lo = by_target_.begin() + first_[q], hi = by_target_.begin() + first_[q + 1];
    std::iota(lo, hi, first_[q]);
    std::sort(lo, hi, [&](int a, int b) { return target_[static_cast<std::size_t>(a)] < target_[static_cast<std::size_t>(b)]; });
  }
  for (int q : nba.accepting_states()) accepting_[static_cast<std::size_t>(q)] = true;
  dist_accept_ = automata::distance_to_acceptance(nba);
}

int RelaxedProduct::transition(int q, int q2) const {
  const auto lo = by_target_.begin() + first_[static_cast<std::size_t>(q)];
  const auto hi = by_target_.begin() + first_[static_cast<std::size_t>(q) + 1];
  const auto it = std::lower_bound(lo, hi, q2, [&](int t, int v) { return target_[static_cast<std::size_t>(t)] < v; });
  return it != hi && target_[static_cast<std::size_t>(*it)] == q2 ? *it : -1;
}

const automata::Guard& RelaxedProduct::guard(int q, int q2) const {
  static const automata::Guard kFalse;
  const int t = transition(q, q2);
  return t < 0 ? kFalse : guards_[static_cast<std::size_t>(t)];
}

int RelaxedProduct::violation(std::uint64_t label, int q, int q2) const {
  const int t = q == q2 ? self_loop(q) : transition(q, q2);
  return t < 0 ? -1 : transition_violation(label, t);
}

int RelaxedProduct::crossing_violation(const std::vector<std::uint64_t>& labels, int q) const {
  int v = 0;
  for (std::size_t j = 1; j + 1 < labels.size(); ++j) {
    const int d = violation(labels[j], q, q);
    if (d < 0) return -1;
    v += d;
  }
  return v;
}

std::optional<int> RelaxedProduct::edge_violation(const std::vector<std::uint64_t>& labels, int q, int q2) const {
  const int first = violation(labels.front(), q, q2);
  const int inside = crossing_violation(labels, q2);
  if (first < 0 || inside < 0 || (!relax_ && first + inside > 0)) return std::nullopt;
  return first + inside;
}

std::vector<int> RelaxedProduct::distances_to(const std::vector<bool>& targets,
                                              const std::function<bool(int, int)>& usable) const {
  const auto n = static_cast<std::size_t>(nba_.num_states());
  std::vector<std::vector<int>> pred(n);
  for (int q = 0; q < nba_.num_states(); ++q)
    for (int q2 : successors(q))
      if (q2 != q && (!usable || usable(q, q2))) pred[static_cast<std::size_t>(q2)].push_back(q);
  std::vector<int> dist(n, -1);
  std::deque<int> todo;
  for (std::size_t q = 0; q < n; ++q)
    if (targets[q]) { dist[q] = 0; todo.push_back(static_cast<int>(q)); }
  while (!todo.empty()) {
    const int q = todo.front();
    todo.pop_front();
    for (int p : pred[static_cast<std::size_t>(q)])
      if (dist[static_cast<std::size_t>(p)] < 0) {
        dist[static_cast<std::size_t>(p)] = dist[static_cast<std::size_t>(q)] + 1;
        todo.push_back(p);
      }
  }
  return dist;
}

}  // namespace mvltl::planning
