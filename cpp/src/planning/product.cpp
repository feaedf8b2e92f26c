#include "mvltl/planning/product.hpp"

#include <deque>
#include <stdexcept>

#include "mvltl/automata/analysis.hpp"

namespace mvltl::planning {

RelaxedProduct::RelaxedProduct(const automata::Buchi& nba, bool relax)
    : nba_(nba), relax_(relax),
      guards_(static_cast<std::size_t>(nba.num_states()) * static_cast<std::size_t>(nba.num_states())),
      succ_(static_cast<std::size_t>(nba.num_states())),
      accepting_(static_cast<std::size_t>(nba.num_states()), false) {
  if (!nba.is_state_based()) throw std::invalid_argument("RelaxedProduct needs a state-based automaton");
  for (const automata::Edge& e : nba.edges()) {
    auto& g = guards_[index(e.src, e.dst)];
    if (g.is_false()) succ_[static_cast<std::size_t>(e.src)].push_back(e.dst);
    g = g | e.guard;
  }
  for (int q : nba.accepting_states()) accepting_[static_cast<std::size_t>(q)] = true;
  dist_accept_ = automata::distance_to_acceptance(nba);
}

int RelaxedProduct::violation(std::uint64_t label, int q, int q2) const {
  const auto& g = guard(q, q2);
  return g.is_false() ? -1 : g.distance(label);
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
