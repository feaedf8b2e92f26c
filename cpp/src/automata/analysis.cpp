#include "mvltl/automata/analysis.hpp"

#include <algorithm>
#include <deque>
#include <functional>
#include <stdexcept>

namespace mvltl::automata {
namespace {

// Iterative Tarjan over an implicit graph with nodes [0, n) and a successor callback.
Sccs tarjan(int n, const std::function<void(int, std::vector<int>&)>& successors, const std::vector<int>& roots) {
  Sccs r;
  r.comp.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0);
  std::vector<int> stack;
  std::vector<bool> on_stack(static_cast<std::size_t>(n), false);
  struct Frame { int v; std::vector<int> succ; std::size_t next; };
  int counter = 0;
  for (int root : roots) {
    if (index[static_cast<std::size_t>(root)] != -1) continue;
    std::vector<Frame> call;
    auto push = [&](int v) {
      index[static_cast<std::size_t>(v)] = low[static_cast<std::size_t>(v)] = counter++;
      stack.push_back(v);
      on_stack[static_cast<std::size_t>(v)] = true;
      Frame f{v, {}, 0};
      successors(v, f.succ);
      call.push_back(std::move(f));
    };
    push(root);
    while (!call.empty()) {
      Frame& f = call.back();
      if (f.next < f.succ.size()) {
        const int w = f.succ[f.next++];
        if (index[static_cast<std::size_t>(w)] == -1) {
          push(w);
        } else if (on_stack[static_cast<std::size_t>(w)]) {
          low[static_cast<std::size_t>(f.v)] = std::min(low[static_cast<std::size_t>(f.v)], index[static_cast<std::size_t>(w)]);
        }
        continue;
      }
      const int v = f.v;
      if (low[static_cast<std::size_t>(v)] == index[static_cast<std::size_t>(v)]) {
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[static_cast<std::size_t>(w)] = false;
          r.comp[static_cast<std::size_t>(w)] = r.count;
        } while (w != v);
        ++r.count;
      }
      call.pop_back();
      if (!call.empty())
        low[static_cast<std::size_t>(call.back().v)] = std::min(low[static_cast<std::size_t>(call.back().v)], low[static_cast<std::size_t>(v)]);
    }
  }
  return r;
}

}  // namespace

Sccs strongly_connected_components(const Buchi& a) {
  std::vector<int> roots(static_cast<std::size_t>(a.num_states()));
  for (int i = 0; i < a.num_states(); ++i) roots[static_cast<std::size_t>(i)] = i;
  std::rotate(roots.begin(), roots.begin() + a.initial(), roots.begin() + a.initial() + 1);
  return tarjan(
      a.num_states(),
      [&](int v, std::vector<int>& out) {
        for (int e : a.out(v)) out.push_back(a.edges()[static_cast<std::size_t>(e)].dst);
      },
      roots);
}

Sccs strongly_connected_components(const std::vector<std::vector<int>>& succ) {
  std::vector<int> roots(succ.size());
  for (std::size_t i = 0; i < succ.size(); ++i) roots[i] = static_cast<int>(i);
  return tarjan(
      static_cast<int>(succ.size()),
      [&](int v, std::vector<int>& out) {
        const auto& s = succ[static_cast<std::size_t>(v)];
        out.insert(out.end(), s.begin(), s.end());
      },
      roots);
}

bool accepts_lasso(const Buchi& a, const std::vector<Letter>& prefix, const std::vector<Letter>& cycle) {
  if (cycle.empty()) throw std::invalid_argument("accepts_lasso: the cycle of a lasso word must not be empty");
  const int len = static_cast<int>(prefix.size() + cycle.size());
  const int p = static_cast<int>(prefix.size());
  auto letter_at = [&](int i) { return i < p ? prefix[static_cast<std::size_t>(i)] : cycle[static_cast<std::size_t>(i - p)]; };
  auto succ_pos = [&](int i) { return i + 1 < len ? i + 1 : p; };
  const int n = a.num_states() * len;
  auto node = [&](State q, int i) { return q * len + i; };
  auto successors = [&](int v, std::vector<int>& out) {
    const State q = v / len;
    const int i = v % len;
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      if (ed.guard.contains(letter_at(i))) out.push_back(node(ed.dst, succ_pos(i)));
    }
  };
  Sccs s = tarjan(n, successors, {node(a.initial(), 0)});
  // Accepting iff some reachable SCC holds an accepting edge between two of its nodes.
  for (int v = 0; v < n; ++v) {
    if (s.comp[static_cast<std::size_t>(v)] < 0) continue;
    const State q = v / len;
    const int i = v % len;
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      if (!ed.accepting || !ed.guard.contains(letter_at(i))) continue;
      if (s.comp[static_cast<std::size_t>(node(ed.dst, succ_pos(i)))] == s.comp[static_cast<std::size_t>(v)]) return true;
    }
  }
  return false;
}

std::vector<int> distance_to_acceptance(const Buchi& a) {
  const Sccs s = strongly_connected_components(a);
  const auto n = static_cast<std::size_t>(a.num_states());
  std::vector<int> dist(n, -1);
  std::vector<std::vector<State>> pred(n);
  std::deque<State> todo;
  for (const Edge& e : a.edges()) {
    pred[static_cast<std::size_t>(e.dst)].push_back(e.src);
    if (e.accepting && s.comp[static_cast<std::size_t>(e.src)] == s.comp[static_cast<std::size_t>(e.dst)] &&
        dist[static_cast<std::size_t>(e.src)] != 0) {
      dist[static_cast<std::size_t>(e.src)] = 0;
      todo.push_back(e.src);
    }
  }
  while (!todo.empty()) {  // backward BFS from the sources of accepting cycle edges
    const State q = todo.front();
    todo.pop_front();
    for (State p : pred[static_cast<std::size_t>(q)])
      if (dist[static_cast<std::size_t>(p)] == -1) {
        dist[static_cast<std::size_t>(p)] = dist[static_cast<std::size_t>(q)] + 1;
        todo.push_back(p);
      }
  }
  return dist;
}

std::vector<bool> has_accepting_lasso(const Buchi& a) {
  const std::vector<int> d = distance_to_acceptance(a);
  std::vector<bool> r(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) r[i] = d[i] >= 0;
  return r;
}

int violation(const Buchi& a, Letter sigma, State q, State q2) {
  if (q < 0 || q >= a.num_states() || q2 < 0 || q2 >= a.num_states())
    throw std::invalid_argument("violation: no such state");
  int best = -1;
  for (int e : a.out(q)) {
    const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
    if (ed.dst != q2) continue;
    const int d = ed.guard.distance(sigma);
    if (best < 0 || d < best) best = d;
  }
  return best;
}

}  // namespace mvltl::automata
