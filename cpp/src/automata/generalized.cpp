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

}  // namespace

Generalized reduce_generalized(const Generalized& g, int max_states) {
  const int n = static_cast<int>(g.states.size());
  if (n < 2 || n > max_states || g.num_sets > 64) return g;
  const auto N = static_cast<std::size_t>(n);
  auto edges = split_marks(g);
  if (too_big_to_simulate(edges)) return g;
  clear_useless_marks(edges, g.num_sets);
  const auto sim = direct_simulation(edges);
  const std::vector<int> cls = simulation_classes(sim);
  std::vector<std::size_t> rep(N);
  for (std::size_t p = 0; p < N; ++p) rep[p] = static_cast<std::size_t>(cls[p]);
  // Quotient, renumbered breadth-first from the initial state's class.
  std::vector<int> id(N, -1);
  std::vector<std::size_t> order{rep[0]};
  id[rep[0]] = 0;
  Generalized r;
  r.num_sets = g.num_sets;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t p = order[k];
    r.states.push_back(g.states[p]);
    r.edges.emplace_back();
    for (std::size_t x = 0; x < edges[p].size(); ++x) {
      // Little brothers: letters a sibling offers to a state strictly simulating e.dst, with
      // at least e's marks, are not needed on e.
      if (little_brother(edges[p], x, sim)) continue;
      const MarkedEdge& e = edges[p][x];
      const std::size_t d = rep[static_cast<std::size_t>(e.dst)];
      if (id[d] < 0) {
        id[d] = static_cast<int>(order.size());
        order.push_back(d);
      }
      GEdge out{static_cast<int>(d), e.guard, {}};  // dst renumbered below
      for (int set = 0; set < g.num_sets; ++set)
        if (!(e.marks >> set & 1)) out.acc.emplace_back(set, Guard::falsity());
      r.edges.back().push_back(std::move(out));
    }
  }
  for (auto& out : r.edges)
    for (GEdge& e : out) e.dst = id[static_cast<std::size_t>(e.dst)];
  return r;
}

}  // namespace mvltl::automata::detail
