#include "generalized.hpp"

#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/buchi.hpp"
#include "simulation.hpp"

namespace mvltl::automata::detail {
namespace {

// The edges with their acceptance sets made explicit: the tableau's per-set conditions split
// each guard into pieces of constant marks.
MarkedEdges split_marks(const Generalized& g) {
  const Marks all = g.num_sets == 64 ? ~Marks{0} : (Marks{1} << g.num_sets) - 1;
  std::vector<std::vector<MarkedEdge>> out(g.states.size());
  for (std::size_t s = 0; s < g.states.size(); ++s)
    for (const GEdge& e : g.edges[s]) {
      Marks implicit = all;  // sets without a condition are fulfilled on the whole guard
      for (const auto& [set, cond] : e.acc) implicit &= ~(Marks{1} << set);
      std::vector<MarkedEdge> pieces{{e.dst, e.guard, implicit}};
      for (const auto& [set, cond] : e.acc) {
        std::vector<MarkedEdge> next;
        for (const MarkedEdge& p : pieces) {
          Guard in = p.guard & cond, out_ = p.guard & !cond;
          if (!in.is_false()) next.push_back({p.dst, std::move(in), p.marks | Marks{1} << set});
          if (!out_.is_false()) next.push_back({p.dst, std::move(out_), p.marks});
        }
        pieces.swap(next);
      }
      for (MarkedEdge& p : pieces) out[s].push_back(std::move(p));
    }
  return out;
}

// Marks only matter on transitions inside an SCC whose internal marks cover every set.
void clear_useless_marks(std::vector<std::vector<MarkedEdge>>& edges, int num_sets) {
  const int n = static_cast<int>(edges.size());
  Buchi shape(std::vector<std::string>{}, n, 0);
  for (int s = 0; s < n; ++s)
    for (const MarkedEdge& e : edges[static_cast<std::size_t>(s)]) shape.add_edge(s, e.dst, Guard::truth(), false);
  const Sccs sccs = strongly_connected_components(shape);
  const Marks all = num_sets == 64 ? ~Marks{0} : (Marks{1} << num_sets) - 1;
  std::vector<Marks> seen(static_cast<std::size_t>(sccs.count), 0);
  std::vector<bool> cyclic(static_cast<std::size_t>(sccs.count), false);
  for (int s = 0; s < n; ++s)
    for (const MarkedEdge& e : edges[static_cast<std::size_t>(s)])
      if (sccs.comp[static_cast<std::size_t>(s)] == sccs.comp[static_cast<std::size_t>(e.dst)]) {
        cyclic[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(s)])] = true;
        seen[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(s)])] |= e.marks;
      }
  for (int s = 0; s < n; ++s) {
    const auto c = static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(s)]);
    const bool accepting = cyclic[c] && seen[c] == all;
    for (MarkedEdge& e : edges[static_cast<std::size_t>(s)])
      if (!accepting || sccs.comp[static_cast<std::size_t>(e.dst)] != static_cast<int>(c)) e.marks = 0;
  }
}

// The marked automaton being reduced: edges per state, the initial state and each state's
// formula (the representative's, for printing only).
struct Marked {
  MarkedEdges edges;
  int init = 0;
  std::vector<ltl::Formula> names;
};

std::size_t count_edges(const MarkedEdges& edges) {
  std::size_t m = 0;
  for (const auto& out : edges) m += out.size();
  return m;
}

// Keeps the states reachable from the initial one that can reach an SCC whose internal marks
// cover every set (the others carry no accepting run), renumbered breadth-first; parallel
// edges with the same target and marks are joined (their guards or-ed), in a fixed order.
Marked compact(const Marked& a, int num_sets) {
  const int n = static_cast<int>(a.edges.size());
  Buchi shape(std::vector<std::string>{}, n, a.init);
  for (int s = 0; s < n; ++s)
    for (const MarkedEdge& e : a.edges[static_cast<std::size_t>(s)]) shape.add_edge(s, e.dst, Guard::truth(), false);
  const Sccs sccs = strongly_connected_components(shape);
  const Marks all = num_sets == 64 ? ~Marks{0} : (Marks{1} << num_sets) - 1;
  std::vector<Marks> seen(static_cast<std::size_t>(sccs.count), 0);
  std::vector<bool> cyclic(static_cast<std::size_t>(sccs.count), false);
  for (int s = 0; s < n; ++s)
    for (const MarkedEdge& e : a.edges[static_cast<std::size_t>(s)])
      if (sccs.comp[static_cast<std::size_t>(s)] == sccs.comp[static_cast<std::size_t>(e.dst)]) {
        cyclic[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(s)])] = true;
        seen[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(s)])] |= e.marks;
      }
  // live: can reach an accepting SCC (backward closure over the reversed edges).
  std::vector<std::vector<int>> preds(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s)
    for (const MarkedEdge& e : a.edges[static_cast<std::size_t>(s)]) preds[static_cast<std::size_t>(e.dst)].push_back(s);
  std::vector<bool> live(static_cast<std::size_t>(n), false);
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    const auto c = static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(s)]);
    if (cyclic[c] && seen[c] == all) {
      live[static_cast<std::size_t>(s)] = true;
      stack.push_back(s);
    }
  }
  while (!stack.empty()) {
    const int s = stack.back();
    stack.pop_back();
    for (int p : preds[static_cast<std::size_t>(s)])
      if (!live[static_cast<std::size_t>(p)]) {
        live[static_cast<std::size_t>(p)] = true;
        stack.push_back(p);
      }
  }
  Marked r;
  if (!live[static_cast<std::size_t>(a.init)]) {  // empty language: one state, no edge
    r.edges.emplace_back();
    r.names.push_back(a.names[static_cast<std::size_t>(a.init)]);
    return r;
  }
  std::vector<int> id(static_cast<std::size_t>(n), -1);
  std::vector<int> order{a.init};
  id[static_cast<std::size_t>(a.init)] = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    std::vector<MarkedEdge> out;
    for (const MarkedEdge& e : a.edges[static_cast<std::size_t>(order[k])]) {
      if (!live[static_cast<std::size_t>(e.dst)] || e.guard.is_false()) continue;
      if (id[static_cast<std::size_t>(e.dst)] < 0) {
        id[static_cast<std::size_t>(e.dst)] = static_cast<int>(order.size());
        order.push_back(e.dst);
      }
      const int d = id[static_cast<std::size_t>(e.dst)];
      bool joined = false;
      for (MarkedEdge& o : out)
        if (o.dst == d && o.marks == e.marks) {
          o.guard = o.guard | e.guard;
          joined = true;
          break;
        }
      if (!joined) out.push_back({d, e.guard, e.marks});
    }
    r.edges.push_back(std::move(out));
    r.names.push_back(a.names[static_cast<std::size_t>(order[k])]);
  }
  return r;
}

// Quotient by mutual direct simulation; the representative keeps its edges, less the little
// brothers (a sibling covers the letters, with at least the marks, toward a state strictly
// simulating the target).
Marked direct_quotient(const Marked& a) {
  const auto sim = direct_simulation(a.edges);
  const std::vector<int> cls = simulation_classes(sim);
  Marked r{MarkedEdges(a.edges.size()), cls[static_cast<std::size_t>(a.init)], a.names};
  for (std::size_t p = 0; p < a.edges.size(); ++p) {
    if (cls[p] != static_cast<int>(p)) continue;
    for (std::size_t x = 0; x < a.edges[p].size(); ++x) {
      if (little_brother(a.edges[p], x, sim)) continue;
      const MarkedEdge& e = a.edges[p][x];
      r.edges[p].push_back({cls[static_cast<std::size_t>(e.dst)], e.guard, e.marks});
    }
  }
  return r;
}

// Quotient by mutual cosimulation (direct simulation of the reversed automaton, from "q is
// initial if p is"): the class keeps the edges of all its members. Sound for generalised
// acceptance as for Büchi acceptance (docs/translator.md, section 4): every finite run into a
// member is matched by one into any other member with at least the same marks at each step,
// so every accepting run of the quotient has, by König's lemma, an accepting original run.
Marked cosimulation_quotient(const Marked& a) {
  const std::size_t n = a.edges.size();
  MarkedEdges incoming(n);
  for (std::size_t s = 0; s < n; ++s)
    for (const MarkedEdge& e : a.edges[s]) incoming[static_cast<std::size_t>(e.dst)].push_back({static_cast<int>(s), e.guard, e.marks});
  std::vector<std::vector<char>> start(n, std::vector<char>(n, 1));
  for (std::size_t q = 0; q < n; ++q)
    if (static_cast<int>(q) != a.init) start[static_cast<std::size_t>(a.init)][q] = 0;
  const auto cosim = direct_simulation(incoming, std::move(start));
  const std::vector<int> cls = simulation_classes(cosim);
  // The quotient's incoming edges, per class (representative) of the target.
  MarkedEdges into(n);
  for (std::size_t s = 0; s < n; ++s)
    for (const MarkedEdge& e : a.edges[s])
      into[static_cast<std::size_t>(cls[static_cast<std::size_t>(e.dst)])].push_back({cls[s], e.guard, e.marks});
  Marked r{MarkedEdges(n), cls[static_cast<std::size_t>(a.init)], a.names};
  for (std::size_t p = 0; p < n; ++p)
    for (std::size_t k = 0; k < into[p].size(); ++k)
      if (!little_brother(into[p], k, cosim))  // an edge from a strictly cosimulating source covers it
        r.edges[static_cast<std::size_t>(into[p][k].dst)].push_back({static_cast<int>(p), into[p][k].guard, into[p][k].marks});
  return r;
}

}  // namespace

Generalized reduce_generalized(const Generalized& g, int max_states) {
  const int n = static_cast<int>(g.states.size());
  if (n < 2 || n > max_states || g.num_sets > 64) return g;
  Marked cur{split_marks(g), 0, g.states};
  if (too_big_to_simulate(cur.edges)) return g;
  // Iterated direct simulation and cosimulation (Spot's reduce_iterated): each quotient can
  // make states of the other relation equivalent. Marks are cleared outside accepting SCCs and
  // dead states removed before every round. At most 4 rounds; stops when a round changes
  // neither the state nor the edge count.
  for (int round = 0; round < 4; ++round) {
    const std::size_t states = cur.edges.size(), edges = count_edges(cur.edges);
    clear_useless_marks(cur.edges, g.num_sets);
    cur = compact(cur, g.num_sets);
    if (cur.edges.size() > 1) cur = compact(direct_quotient(cur), g.num_sets);
    if (cur.edges.size() > 1) cur = compact(cosimulation_quotient(cur), g.num_sets);
    if (cur.edges.size() == states && count_edges(cur.edges) == edges) break;
  }
  Generalized r;
  r.num_sets = g.num_sets;
  r.states = cur.names;
  for (const auto& out : cur.edges) {
    r.edges.emplace_back();
    for (const MarkedEdge& e : out) {
      GEdge ge{e.dst, e.guard, {}};
      for (int set = 0; set < g.num_sets; ++set)
        if (!(e.marks >> set & 1)) ge.acc.emplace_back(set, Guard::falsity());
      r.edges.back().push_back(std::move(ge));
    }
  }
  return r;
}

}  // namespace mvltl::automata::detail
