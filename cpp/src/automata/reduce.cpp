#include "mvltl/automata/reduce.hpp"

#include <deque>
#include <map>
#include <tuple>

#include "mvltl/automata/analysis.hpp"
#include "simulation.hpp"

namespace mvltl::automata {
namespace {

// Copies the states in `keep` (renumbered breadth-first from the initial state) and the
// edges between them.
Buchi restrict_to(const Buchi& a, const std::vector<bool>& keep) {
  if (!keep[static_cast<std::size_t>(a.initial())]) {
    Buchi empty(a.aps(), 1, 0);
    empty.set_name(a.name());
    return empty;
  }
  std::vector<int> id(static_cast<std::size_t>(a.num_states()), -1);
  std::vector<State> order{a.initial()};
  id[static_cast<std::size_t>(a.initial())] = 0;
  for (std::size_t k = 0; k < order.size(); ++k)
    for (int e : a.out(order[k])) {
      const State d = a.edges()[static_cast<std::size_t>(e)].dst;
      if (keep[static_cast<std::size_t>(d)] && id[static_cast<std::size_t>(d)] < 0) {
        id[static_cast<std::size_t>(d)] = static_cast<int>(order.size());
        order.push_back(d);
      }
    }
  Buchi r(a.aps(), static_cast<int>(order.size()), 0);
  r.set_name(a.name());
  for (State q : order)
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      if (id[static_cast<std::size_t>(ed.dst)] >= 0)
        r.add_edge(id[static_cast<std::size_t>(q)], id[static_cast<std::size_t>(ed.dst)], ed.guard, ed.accepting);
    }
  return r;
}

}  // namespace

Buchi remove_useless_states(const Buchi& a) {
  const std::vector<bool> live = has_accepting_lasso(a);
  return restrict_to(a, live);
}

Buchi drop_dominated_edges(const Buchi& a) {
  Buchi r(a.aps(), a.num_states(), a.initial());
  r.set_name(a.name());
  for (const Edge& e : a.edges()) {
    Guard g = e.guard;
    if (!e.accepting) {
      for (int o : a.out(e.src)) {
        const Edge& other = a.edges()[static_cast<std::size_t>(o)];
        if (!other.accepting || other.dst != e.dst) continue;
        if (g.implies(other.guard)) {
          g = Guard::falsity();
        } else {
          Guard rest = g & !other.guard;  // keep the guard no larger than it was
          if (rest.cubes().size() <= g.cubes().size()) g = rest;
        }
      }
    }
    r.add_edge(e.src, e.dst, g, e.accepting);
  }
  return r;
}

Buchi merge_bisimilar_states(const Buchi& a) {
  const auto n = static_cast<std::size_t>(a.num_states());
  std::vector<int> cls(n, 0);
  int count = 1;
  // Signature of a state: per (class of destination, accepting) the union of its guards.
  // States are bucketed by the keys, then split by semantic guard equality (Guard::equivalent;
  // no canonical form: prime-implicant sets can be exponentially large).
  using Keys = std::vector<std::pair<int, bool>>;
  for (;;) {
    std::map<std::pair<int, Keys>, std::vector<std::pair<std::vector<Guard>, int>>> buckets;
    std::vector<int> next(n);
    int new_count = 0;
    for (State q = 0; q < a.num_states(); ++q) {
      std::map<std::pair<int, bool>, Guard> by_target;
      for (int e : a.out(q)) {
        const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
        Guard& g = by_target[{cls[static_cast<std::size_t>(ed.dst)], ed.accepting}];
        g = g | ed.guard;
      }
      Keys keys;
      std::vector<Guard> guards;
      for (auto& [key, g] : by_target) {
        keys.push_back(key);
        guards.push_back(std::move(g));
      }
      auto& bucket = buckets[{cls[static_cast<std::size_t>(q)], keys}];
      int id = -1;
      for (auto& [rep_guards, rep_id] : bucket) {
        bool same = true;
        for (std::size_t k = 0; k < guards.size() && same; ++k)
          same = guards[k] == rep_guards[k] || guards[k].equivalent(rep_guards[k]);
        if (same) { id = rep_id; break; }
      }
      if (id < 0) {
        id = new_count++;
        bucket.emplace_back(std::move(guards), id);
      }
      next[static_cast<std::size_t>(q)] = id;
    }
    cls.swap(next);
    if (new_count == count) break;
    count = new_count;
  }
  // One representative per class carries the class's edges.
  std::vector<State> rep(static_cast<std::size_t>(count), -1);
  for (State q = 0; q < a.num_states(); ++q)
    if (rep[static_cast<std::size_t>(cls[static_cast<std::size_t>(q)])] < 0) rep[static_cast<std::size_t>(cls[static_cast<std::size_t>(q)])] = q;
  Buchi quotient(a.aps(), count, cls[static_cast<std::size_t>(a.initial())]);
  quotient.set_name(a.name());
  for (int c = 0; c < count; ++c)
    for (int e : a.out(rep[static_cast<std::size_t>(c)])) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      quotient.add_edge(c, cls[static_cast<std::size_t>(ed.dst)], ed.guard, ed.accepting);
    }
  std::vector<bool> all(static_cast<std::size_t>(count), true);
  return restrict_to(quotient, all);  // renumber breadth-first
}

Buchi reduce_direct_simulation(const Buchi& a, int max_states) {
  const int n = a.num_states();
  if (n > max_states || n < 2) return a;
  const auto N = static_cast<std::size_t>(n);
  detail::MarkedEdges edges(N);
  for (const Edge& e : a.edges())
    edges[static_cast<std::size_t>(e.src)].push_back({e.dst, e.guard, e.accepting ? detail::Marks{1} : 0});
  if (detail::too_big_to_simulate(edges)) return a;
  const auto sim = detail::direct_simulation(edges);
  const std::vector<int> rep = detail::simulation_classes(sim);  // the smallest state of each class
  Buchi r(a.aps(), n, rep[static_cast<std::size_t>(a.initial())]);
  r.set_name(a.name());
  for (State p = 0; p < n; ++p) {
    if (rep[static_cast<std::size_t>(p)] != p) continue;
    const auto& out = edges[static_cast<std::size_t>(p)];
    // Little brothers (a sibling offers the letters to a state strictly simulating the target,
    // at least as accepting) are dropped.
    for (std::size_t k = 0; k < out.size(); ++k)
      if (!detail::little_brother(out, k, sim))
        r.add_edge(p, rep[static_cast<std::size_t>(out[k].dst)], out[k].guard, out[k].marks != 0);
  }
  std::vector<bool> keep(N, false);
  for (State p = 0; p < n; ++p) keep[static_cast<std::size_t>(p)] = rep[static_cast<std::size_t>(p)] == p;
  return remove_useless_states(restrict_to(r, keep));
}

Buchi reduce_cosimulation(const Buchi& a, int max_states) {
  const int n = a.num_states();
  if (n > max_states || n < 2) return a;
  const auto N = static_cast<std::size_t>(n);
  detail::MarkedEdges incoming(N);  // the reversed automaton
  for (const Edge& e : a.edges())
    incoming[static_cast<std::size_t>(e.dst)].push_back({e.src, e.guard, e.accepting ? detail::Marks{1} : 0});
  if (detail::too_big_to_simulate(incoming)) return a;
  std::vector<std::vector<char>> start(N, std::vector<char>(N, 1));
  for (std::size_t q = 0; q < N; ++q)
    if (static_cast<State>(q) != a.initial()) start[static_cast<std::size_t>(a.initial())][q] = 0;
  const auto cosim = detail::direct_simulation(incoming, std::move(start));
  const std::vector<int> rep = detail::simulation_classes(cosim);
  std::vector<bool> keep(N, false);
  for (State p = 0; p < n; ++p) keep[static_cast<std::size_t>(p)] = rep[static_cast<std::size_t>(p)] == p;
  Buchi r(a.aps(), n, rep[static_cast<std::size_t>(a.initial())]);
  r.set_name(a.name());
  // A class has the edges of all its members, less the incoming little brothers: an edge into
  // a class is dropped when another one into it, with at least its letters and marks, comes
  // from a class that strictly cosimulates its source (docs/translator.md, section 4).
  detail::MarkedEdges into(N);
  for (const Edge& e : a.edges())
    into[static_cast<std::size_t>(rep[static_cast<std::size_t>(e.dst)])].push_back(
        {rep[static_cast<std::size_t>(e.src)], e.guard, e.accepting ? detail::Marks{1} : 0});
  for (std::size_t p = 0; p < N; ++p)
    for (std::size_t k = 0; k < into[p].size(); ++k)
      if (!detail::little_brother(into[p], k, cosim))
        r.add_edge(into[p][k].dst, static_cast<State>(p), into[p][k].guard, into[p][k].marks != 0);
  return remove_useless_states(restrict_to(r, keep));
}

Buchi to_state_based(const Buchi& a) {
  if (a.is_state_based()) return a;
  // State (q, b): b = the edge that entered q was accepting; (q, 1) accepts on every edge.
  std::map<std::pair<State, bool>, State> index;
  std::deque<std::pair<State, bool>> todo;
  Buchi r(a.aps(), 1, 0);
  r.set_name(a.name());
  index[{a.initial(), false}] = 0;
  todo.emplace_back(a.initial(), false);
  while (!todo.empty()) {
    auto [q, b] = todo.front();
    todo.pop_front();
    const State src = index.at({q, b});
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      auto [it, fresh] = index.emplace(std::make_pair(ed.dst, ed.accepting), 0);
      if (fresh) {
        it->second = r.add_state();
        todo.emplace_back(ed.dst, ed.accepting);
      }
      r.add_edge(src, it->second, ed.guard, b);
    }
  }
  return reduce_direct_simulation(merge_bisimilar_states(remove_useless_states(r)));
}

Buchi mark_transient_edges(const Buchi& a, bool accepting) {
  const Sccs sccs = strongly_connected_components(a);
  Buchi r(a.aps(), a.num_states(), a.initial());
  r.set_name(a.name());
  for (const Edge& e : a.edges()) {
    const bool transient = sccs.comp[static_cast<std::size_t>(e.src)] != sccs.comp[static_cast<std::size_t>(e.dst)];
    r.add_edge(e.src, e.dst, e.guard, transient ? accepting : e.accepting);
  }
  return r;
}

Buchi reduce(const Buchi& a) {
  Buchi cur = remove_useless_states(a);
  for (int round = 0; round < 4; ++round) {
    Buchi next = reduce_cosimulation(reduce_direct_simulation(merge_bisimilar_states(drop_dominated_edges(cur))));
    next = remove_useless_states(next);
    const bool same = next.num_states() == cur.num_states() && next.num_edges() == cur.num_edges();
    cur = std::move(next);
    if (same) break;
  }
  return cur;
}

}  // namespace mvltl::automata
