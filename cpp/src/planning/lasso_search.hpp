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
        prefix_(num_nodes, objective), cycle_(num_nodes, objective) {}

  // accepting(node): an accepting product node; preferred(node): an accepting node to try
  // first (where a coarser search found the best lasso). stop_violation: a lasso of that
  // violation (a proven lower bound) cannot be beaten in violation, so the search ends there.
  // max_cycles: at most that many cycle searches (the candidates come cheapest prefix first).
  // The preferred candidates come from the prefix search as it settles them, so a search that
  // ends at one settles only the nodes cheaper than it; the others wait for the whole search.
  template <class Accepting, class Preferred>
  Lasso solve(const std::vector<std::pair<int, Cost>>& initial, Accepting accepting, Preferred preferred,
              double cycle_weight, std::optional<int> stop_violation, int max_cycles) {
    Lasso best;
    int cycles = 0;
    auto done = [&] { return best.found && stop_violation && best.cost.violation <= *stop_violation; };
    // Tries the candidate c; false when no later candidate of its group can do better.
    auto try_candidate = [&](int c) {
      const Cost& pre = prefix_.dist[static_cast<std::size_t>(c)];
      if (best.found && !objective_.less(pre, best.cost)) return false;
      if (done()) return false;
      auto consider = [&](const Cost& cycle, std::vector<int> path) {
        const Cost total{pre.violation + cycle.violation, pre.length + cycle_weight * cycle.length};
        if (best.found && !objective_.less(total, best.cost)) return;
        best.found = true;
        best.cost = total;
        best.prefix = trace(prefix_.parent, c);
        best.cycle = std::move(path);
      };
      if (const std::optional<Cost> t = trivial_(c)) consider(*t, {c});
      if (cycles++ >= max_cycles) return true;
      std::vector<std::pair<int, Cost>> first;
      succ_(c, [&](int next, const Cost& cost) { first.emplace_back(next, cost); });
      cycle_.start(first);
      cycle_.settle_until(succ_, [&](int v) { return v == c; });
      if (cycle_.seen[static_cast<std::size_t>(c)]) {
        std::vector<int> path = trace(cycle_.parent, c, c);
        path.insert(path.begin(), c);
        consider(cycle_.dist[static_cast<std::size_t>(c)], std::move(path));
      }
      return true;
    };
    prefix_.start(initial);
    // The preferred candidates in order of (prefix cost, node): all nodes of one cost settled
    // (a later one cannot be cheaper), then that cost's candidates by node.
    std::vector<int> pending, batch;
    for (bool more = true; more;) {
      if (pending.empty() &&
          !prefix_.settle_until(succ_, [&](int v) { return accepting(v) && preferred(v) && (pending.push_back(v), true); }))
        break;
      const Cost level = prefix_.dist[static_cast<std::size_t>(pending.front())];
      while (prefix_.open_below(level)) prefix_.settle_until(succ_, [&](int v) {
        if (accepting(v) && preferred(v)) pending.push_back(v);
        return true;
      });
      std::size_t same = 0;
      while (same < pending.size() && !objective_.less(level, prefix_.dist[static_cast<std::size_t>(pending[same])])) ++same;
      batch.assign(pending.begin(), pending.begin() + static_cast<long>(same));
      pending.erase(pending.begin(), pending.begin() + static_cast<long>(same));
      std::sort(batch.begin(), batch.end());
      for (int c : batch)
        if (!try_candidate(c)) {
          more = false;
          break;
        }
    }
    if (done()) return best;
    prefix_.settle_until(succ_, [](int) { return false; });
    std::vector<int> others;
    for (int v = 0; v < n_; ++v)
      if (prefix_.seen[static_cast<std::size_t>(v)] && accepting(v) && !preferred(v)) others.push_back(v);
    std::sort(others.begin(), others.end(), [&](int a, int b) {
      const Cost& ca = prefix_.dist[static_cast<std::size_t>(a)];
      const Cost& cb = prefix_.dist[static_cast<std::size_t>(b)];
      return objective_.less(ca, cb) || (!objective_.less(cb, ca) && a < b);
    });
    for (int c : others)
      if (!try_candidate(c)) break;
    return best;
  }

 private:
  // A Dijkstra search that can be paused: settle_until settles nodes, cheapest first (ties:
  // the smaller node), until `stop(node)` is true for a settled node (then true) or nothing is
  // left (false). A source's parent is -2 (a path's first edge comes from outside the search).
  struct Dijkstra {
    using Item = std::pair<Cost, int>;
    struct Worse {
      const Objective* objective;
      bool operator()(const Item& a, const Item& b) const {
        return objective->less(b.first, a.first) || (!objective->less(a.first, b.first) && a.second > b.second);
      }
    };
    const Objective& objective;
    std::vector<Cost> dist;
    std::vector<int> parent;
    std::vector<bool> seen, queued;
    std::priority_queue<Item, std::vector<Item>, Worse> open;

    Dijkstra(int n, const Objective& o)
        : objective(o), dist(static_cast<std::size_t>(n)), parent(static_cast<std::size_t>(n), -1),
          seen(static_cast<std::size_t>(n), false), queued(static_cast<std::size_t>(n), false), open(Worse{&o}) {}

    void relax(int v, const Cost& c, int from) {
      const auto i = static_cast<std::size_t>(v);
      if (seen[i] || (queued[i] && !objective.less(c, dist[i]))) return;
      queued[i] = true;
      dist[i] = c;
      parent[i] = from;
      open.push({c, v});
    }
    void start(const std::vector<std::pair<int, Cost>>& sources) {
      std::fill(seen.begin(), seen.end(), false);
      std::fill(queued.begin(), queued.end(), false);
      std::fill(parent.begin(), parent.end(), -1);
      open = decltype(open)(Worse{&objective});
      for (const auto& [v, c] : sources) relax(v, c, -2);
    }
    void drop_stale() {
      while (!open.empty() && (seen[static_cast<std::size_t>(open.top().second)] ||
                               objective.less(dist[static_cast<std::size_t>(open.top().second)], open.top().first)))
        open.pop();
    }
    // True while a node of cost <= `level` may still be settled.
    bool open_below(const Cost& level) {
      drop_stale();
      return !open.empty() && !objective.less(level, open.top().first);
    }
    template <class Next, class Stop>
    bool settle_until(Next& succ, Stop&& stop) {
      for (drop_stale(); !open.empty(); drop_stale()) {
        const auto [c, v] = open.top();
        open.pop();
        seen[static_cast<std::size_t>(v)] = true;
        succ(v, [&](int next, const Cost& step) { relax(next, c + step, v); });
        if (stop(v)) return true;
      }
      return false;
    }
  };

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
  Dijkstra prefix_, cycle_;
};

}  // namespace mvltl::planning::detail
