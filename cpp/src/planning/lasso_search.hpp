#pragma once
// Private to planning/: the cheapest lasso (a path from the start to an accepting node, then
// a cycle of at least one edge back to it) in an explicit weighted graph, by Dijkstra. Costs
// are Cost pairs ordered by an Objective (lexicographic or weighted: both are monotone under
// addition of non-negative costs, which is all Dijkstra needs). Used twice by the violation
// certificate: on the zone abstraction (the lower bound) and on the free-cell roadmap (the
// witness).
#include <algorithm>
#include <limits>
#include <optional>
#include <queue>
#include <utility>
#include <vector>

#include "mvltl/planning/product.hpp"

namespace mvltl::planning::detail {

struct Lasso {
  bool found = false;
  Cost cost;                 // prefix + cycle_weight-scaled cycle
  std::vector<int> prefix;   // start ... accepting node
  std::vector<int> cycle;    // accepting node ... accepting node (>= 2 entries), or just it (trivial)
};

// `succ(node, emit)` calls emit(next, edge cost) for every edge out of node;
// `trivial(node)` is the cost of a stay-put cycle at an accepting node, if it has one.
template <class Succ, class Trivial>
class LassoSearch {
 public:
  LassoSearch(int num_nodes, const Objective& objective, Succ succ, Trivial trivial)
      : n_(num_nodes), objective_(objective), succ_(std::move(succ)), trivial_(std::move(trivial)),
        dist_(static_cast<std::size_t>(num_nodes)), parent_(static_cast<std::size_t>(num_nodes), -1),
        seen_(static_cast<std::size_t>(num_nodes), false) {}

  // accepting(node): an accepting product node; preferred(node): an accepting node to try
  // first (where a coarser search found the best lasso). stop_violation: a lasso of that
  // violation (a proven lower bound) cannot be beaten in violation, so the search ends there.
  // max_cycles: at most that many cycle searches (the candidates come cheapest prefix first).
  template <class Accepting, class Preferred>
  Lasso solve(const std::vector<std::pair<int, Cost>>& initial, Accepting accepting, Preferred preferred,
              double cycle_weight, std::optional<int> stop_violation, int max_cycles) {
    std::vector<Cost> prefix_dist;
    std::vector<int> prefix_parent;
    run(initial, -1);
    prefix_dist = dist_;
    prefix_parent = parent_;
    std::vector<bool> reached = seen_;
    std::vector<int> first_tried, others;
    for (int v = 0; v < n_; ++v)
      if (reached[static_cast<std::size_t>(v)] && accepting(v)) (preferred(v) ? first_tried : others).push_back(v);
    auto by_prefix = [&](int a, int b) {
      const Cost& ca = prefix_dist[static_cast<std::size_t>(a)];
      const Cost& cb = prefix_dist[static_cast<std::size_t>(b)];
      return objective_.less(ca, cb) || (!objective_.less(cb, ca) && a < b);
    };
    std::sort(first_tried.begin(), first_tried.end(), by_prefix);
    std::sort(others.begin(), others.end(), by_prefix);
    Lasso best;
    int cycles = 0;
    for (const std::vector<int>* group : {&first_tried, &others}) {
      for (int c : *group) {
        const Cost& pre = prefix_dist[static_cast<std::size_t>(c)];
        if (best.found && !objective_.less(pre, best.cost)) break;
        if (best.found && stop_violation && best.cost.violation <= *stop_violation) break;
        auto consider = [&](const Cost& cycle, std::vector<int> path) {
          const Cost total{pre.violation + cycle.violation, pre.length + cycle_weight * cycle.length};
          if (best.found && !objective_.less(total, best.cost)) return;
          best.found = true;
          best.cost = total;
          best.prefix = trace(prefix_parent, c);
          best.cycle = std::move(path);
        };
        if (const std::optional<Cost> t = trivial_(c)) consider(*t, {c});
        if (cycles++ >= max_cycles) continue;
        std::vector<std::pair<int, Cost>> first;
        succ_(c, [&](int next, const Cost& cost) { first.emplace_back(next, cost); });
        run(first, c);
        if (seen_[static_cast<std::size_t>(c)]) {
          std::vector<int> path = trace(parent_, c, c);
          path.insert(path.begin(), c);
          consider(dist_[static_cast<std::size_t>(c)], std::move(path));
        }
      }
    }
    return best;
  }

 private:
  // Dijkstra from `sources` (node, cost); stops once `target` is settled (-1: never). A
  // source's parent is -2 (a path's first edge comes from outside the search).
  void run(const std::vector<std::pair<int, Cost>>& sources, int target) {
    std::fill(seen_.begin(), seen_.end(), false);
    std::fill(parent_.begin(), parent_.end(), -1);
    using Item = std::pair<Cost, int>;
    auto worse = [&](const Item& a, const Item& b) {
      return objective_.less(b.first, a.first) || (!objective_.less(a.first, b.first) && a.second > b.second);
    };
    std::priority_queue<Item, std::vector<Item>, decltype(worse)> open(worse);
    std::vector<bool> queued(static_cast<std::size_t>(n_), false);
    auto relax = [&](int v, const Cost& c, int from) {
      const auto i = static_cast<std::size_t>(v);
      if (seen_[i] || (queued[i] && !objective_.less(c, dist_[i]))) return;
      queued[i] = true;
      dist_[i] = c;
      parent_[i] = from;
      open.push({c, v});
    };
    for (const auto& [v, c] : sources) relax(v, c, -2);
    while (!open.empty()) {
      const auto [c, v] = open.top();
      open.pop();
      const auto i = static_cast<std::size_t>(v);
      if (seen_[i] || objective_.less(dist_[i], c)) continue;
      seen_[i] = true;
      if (v == target) return;
      succ_(v, [&](int next, const Cost& step) { relax(next, c + step, v); });
    }
  }

  // The path to `v` by parent links (ending at a source); `stop`: a node that ends it too.
  static std::vector<int> trace(const std::vector<int>& parent, int v, int stop = -1) {
    std::vector<int> path{v};
    for (int p = parent[static_cast<std::size_t>(v)]; p >= 0 && p != stop; p = parent[static_cast<std::size_t>(p)]) path.push_back(p);
    std::reverse(path.begin(), path.end());
    return path;
  }

  int n_;
  const Objective& objective_;
  Succ succ_;
  Trivial trivial_;
  std::vector<Cost> dist_;
  std::vector<int> parent_;
  std::vector<bool> seen_;
};

}  // namespace mvltl::planning::detail
