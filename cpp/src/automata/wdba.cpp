#include "mvltl/automata/wdba.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

#include "mvltl/automata/analysis.hpp"
#include "mvltl/automata/reduce.hpp"

namespace mvltl::automata {
namespace {

using StateSet = std::vector<State>;  // sorted

// The letter classes leaving a subset: (guard, successor subset), guards disjoint, empty
// successors left out. Split edge by edge (no enumeration of letters); nullopt past the limit.
std::optional<std::vector<std::pair<Guard, StateSet>>> successors(const Buchi& a, const StateSet& from, int max_regions,
                                                                  long& splits_left) {
  // Deterministic from here (the guards toward different states are disjoint): no splitting.
  std::map<State, Guard> by_dst;
  for (State q : from)
    for (int e : a.out(q)) {
      const Edge& ed = a.edges()[static_cast<std::size_t>(e)];
      by_dst[ed.dst] = by_dst[ed.dst] | ed.guard;
    }
  bool disjoint = true;
  for (auto i = by_dst.begin(); i != by_dst.end() && disjoint; ++i)
    for (auto j = std::next(i); j != by_dst.end() && disjoint; ++j) disjoint = !i->second.intersects(j->second);
  if (disjoint) {
    std::vector<std::pair<Guard, StateSet>> out;
    for (auto& [dst, g] : by_dst) out.emplace_back(std::move(g), StateSet{dst});
    return out;
  }
  // Split the letters by one successor state (its guard from the subset) at a time.
  std::vector<std::pair<Guard, StateSet>> regions{{Guard::truth(), {}}};
  for (const auto& [d, g] : by_dst) {
    const Guard not_g = !g;
    std::vector<std::pair<Guard, StateSet>> next;
    for (auto& [r, dst] : regions) {
      if (--splits_left < 0) return std::nullopt;
      Guard in = r & g;
      if (in.is_false()) {
        next.emplace_back(std::move(r), std::move(dst));
        continue;
      }
      Guard out = r & not_g;
      StateSet with = dst;
      with.push_back(d);  // by_dst is ordered: the sets stay sorted
      next.emplace_back(std::move(in), std::move(with));
      if (!out.is_false()) next.emplace_back(std::move(out), std::move(dst));
    }
    regions.swap(next);
    if (static_cast<int>(regions.size()) > max_regions) return std::nullopt;
  }
  std::map<StateSet, Guard> merged;
  for (auto& [g, dst] : regions)
    if (!dst.empty()) merged[dst] = merged[dst] | g;
  std::vector<std::pair<Guard, StateSet>> out;
  for (auto& [dst, g] : merged) out.emplace_back(std::move(g), dst);
  return out;
}

struct Subsets {
  std::vector<StateSet> sets;
  Buchi dba;  // deterministic; acceptance not set yet
};

std::optional<Subsets> subset_construction(const Buchi& a, const WdbaLimits& limits) {
  Subsets s;
  s.dba = Buchi(a.aps(), 1, 0);
  std::map<StateSet, State> index;
  s.sets.push_back({a.initial()});
  index[s.sets[0]] = 0;
  long splits_left = limits.max_splits;
  for (std::size_t k = 0; k < s.sets.size(); ++k) {
    const auto succ = successors(a, s.sets[k], limits.max_regions, splits_left);
    if (!succ) return std::nullopt;
    for (const auto& [g, dst] : *succ) {
      auto [it, fresh] = index.emplace(dst, static_cast<State>(s.sets.size()));
      if (fresh) {
        if (static_cast<int>(s.sets.size()) >= limits.max_states) return std::nullopt;
        s.sets.push_back(dst);
        s.dba.add_state();
      }
      s.dba.add_edge(static_cast<State>(k), it->second, g, false);
    }
  }
  return s;
}

// An SCC of the subset automaton accepts when the product of its internal edges with the
// original automaton has a cycle through an accepting edge (Dax et al.: for an obligation all
// cycles of an SCC agree; the final equivalence checks catch the other languages).
std::vector<bool> accepting_sccs(const Buchi& a, const Subsets& s, const Sccs& sccs) {
  std::vector<bool> accepting(static_cast<std::size_t>(sccs.count), false);
  // Product states (p, q) with q in the subset p: all of them, so every edge stays inside.
  std::map<std::pair<State, State>, State> index;
  std::vector<std::pair<State, State>> states;
  const Buchi& d = s.dba;
  for (State p = 0; p < d.num_states(); ++p)
    for (State q : s.sets[static_cast<std::size_t>(p)]) {
      index.emplace(std::make_pair(p, q), static_cast<State>(states.size()));
      states.emplace_back(p, q);
    }
  Buchi product(std::vector<std::string>{}, static_cast<int>(states.size()), 0);
  for (std::size_t k = 0; k < states.size(); ++k) {
    const auto [p, q] = states[k];
    for (int de : d.out(p)) {
      const Edge& dd = d.edges()[static_cast<std::size_t>(de)];
      if (sccs.comp[static_cast<std::size_t>(dd.dst)] != sccs.comp[static_cast<std::size_t>(p)]) continue;
      for (int ae : a.out(q)) {
        const Edge& ad = a.edges()[static_cast<std::size_t>(ae)];
        if (dd.guard.intersects(ad.guard))
          product.add_edge(static_cast<State>(k), index.at({dd.dst, ad.dst}), Guard::truth(), ad.accepting);
      }
    }
  }
  const Sccs ps = strongly_connected_components(product);
  for (const Edge& e : product.edges())
    if (e.accepting && ps.comp[static_cast<std::size_t>(e.src)] == ps.comp[static_cast<std::size_t>(e.dst)])
      accepting[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(states[static_cast<std::size_t>(e.src)].first)])] = true;
  return accepting;
}

// Löding's normal form: colours per SCC, sinks first, even = accepting; a transient SCC takes
// the largest colour below it, so that minimising as a DFA (final = even) is exact.
std::vector<bool> final_states(const Buchi& d, const Sccs& sccs, const std::vector<bool>& accepting) {
  std::vector<int> colour(static_cast<std::size_t>(sccs.count), -1);
  std::vector<std::vector<State>> members(static_cast<std::size_t>(sccs.count));
  for (State p = 0; p < d.num_states(); ++p) members[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(p)])].push_back(p);
  for (int c = 0; c < sccs.count; ++c) {  // reverse topological order: successors first
    int below = -1;
    bool cyclic = false;
    for (State p : members[static_cast<std::size_t>(c)])
      for (int e : d.out(p)) {
        const int dc = sccs.comp[static_cast<std::size_t>(d.edges()[static_cast<std::size_t>(e)].dst)];
        if (dc == c) cyclic = true;
        else below = std::max(below, colour[static_cast<std::size_t>(dc)]);
      }
    int k = std::max(below, 0);
    if (cyclic && (k % 2 == 0) != accepting[static_cast<std::size_t>(c)]) ++k;
    if (!cyclic && below < 0) k = 1;  // a dead end accepts nothing
    colour[static_cast<std::size_t>(c)] = k;
  }
  std::vector<bool> fin(static_cast<std::size_t>(d.num_states()));
  for (State p = 0; p < d.num_states(); ++p) fin[static_cast<std::size_t>(p)] = colour[static_cast<std::size_t>(sccs.comp[static_cast<std::size_t>(p)])] % 2 == 0;
  return fin;
}

// The DBA with every edge leaving a final state accepting; with `complement`, completed by a
// rejecting sink and with the final states flipped.
Buchi with_acceptance(const Buchi& d, const std::vector<bool>& fin, bool complement) {
  Buchi r(d.aps(), d.num_states(), d.initial());
  const State sink = complement ? r.add_state() : -1;
  for (State p = 0; p < d.num_states(); ++p) {
    const bool acc = fin[static_cast<std::size_t>(p)] != complement;
    Guard covered;
    for (int e : d.out(p)) {
      const Edge& ed = d.edges()[static_cast<std::size_t>(e)];
      r.add_edge(p, ed.dst, ed.guard, acc);
      covered = covered | ed.guard;
    }
    if (complement && !covered.is_true()) r.add_edge(p, sink, !covered, acc);
  }
  if (complement) r.add_edge(sink, sink, Guard::truth(), true);
  return r;
}

}  // namespace

std::optional<bool> intersection_empty(const Buchi& a, const Buchi& b, long max_product) {
  // The reachable product, as adjacency lists; each product edge carries whether it is
  // accepting in a (bit 0) and in b (bit 1).
  std::unordered_map<std::uint64_t, int> index;
  auto key = [](State p, State q) { return static_cast<std::uint64_t>(p) << 32 | static_cast<std::uint32_t>(q); };
  std::vector<std::pair<State, State>> states{{a.initial(), b.initial()}};
  index.emplace(key(a.initial(), b.initial()), 0);
  std::vector<std::vector<int>> succ(1);
  std::vector<std::vector<unsigned char>> flags(1);
  for (std::size_t k = 0; k < states.size(); ++k) {
    const auto [p, q] = states[k];
    for (int ea : a.out(p)) {
      const Edge& x = a.edges()[static_cast<std::size_t>(ea)];
      for (int eb : b.out(q)) {
        const Edge& y = b.edges()[static_cast<std::size_t>(eb)];
        if (!x.guard.intersects(y.guard)) continue;
        auto [it, fresh] = index.emplace(key(x.dst, y.dst), static_cast<int>(states.size()));
        if (fresh) {
          if (static_cast<long>(states.size()) >= max_product) return std::nullopt;
          states.emplace_back(x.dst, y.dst);
          succ.emplace_back();
          flags.emplace_back();
        }
        succ[k].push_back(it->second);
        flags[k].push_back(static_cast<unsigned char>((x.accepting ? 1 : 0) | (y.accepting ? 2 : 0)));
      }
    }
  }
  // Non-empty iff some SCC has internal edges accepting in a and in b (parallel edges share
  // nothing: a cycle may pass each of them).
  const Sccs sccs = strongly_connected_components(succ);
  std::vector<unsigned char> seen(static_cast<std::size_t>(sccs.count), 0);
  for (std::size_t v = 0; v < succ.size(); ++v)
    for (std::size_t i = 0; i < succ[v].size(); ++i) {
      const int c = sccs.comp[v];
      if (c != sccs.comp[static_cast<std::size_t>(succ[v][i])]) continue;
      auto& s = seen[static_cast<std::size_t>(c)];
      s = static_cast<unsigned char>(s | flags[v][i]);
      if (s == 3) return false;
    }
  return true;
}

std::optional<Buchi> wdba_candidate(const Buchi& a, const WdbaLimits& limits) {
  auto subsets = subset_construction(a, limits);
  if (!subsets) return std::nullopt;
  const Buchi& d = subsets->dba;
  const Sccs sccs = strongly_connected_components(d);
  const std::vector<bool> fin = final_states(d, sccs, accepting_sccs(a, *subsets, sccs));
  // Minimise as a DFA over "final": bisimulation on edges marked by their source's finality.
  Buchi w = merge_bisimilar_states(remove_useless_states(with_acceptance(d, fin, false)));
  w.set_name(a.name());
  std::vector<bool> wfin(static_cast<std::size_t>(w.num_states()), false);
  for (const Edge& e : w.edges()) wfin[static_cast<std::size_t>(e.src)] = wfin[static_cast<std::size_t>(e.src)] || e.accepting;
  const auto missed = intersection_empty(a, with_acceptance(w, wfin, true), limits.max_product);
  if (!missed || !*missed) return std::nullopt;
  return w;
}

std::optional<Buchi> minimize_obligation(const Buchi& a, const Buchi& negation, const WdbaLimits& limits) {
  // Equivalence: L(a) ⊆ L(w) (in wdba_candidate) and L(w) ∩ L(¬a) = ∅.
  auto w = wdba_candidate(a, limits);
  if (!w) return std::nullopt;
  const auto extra = intersection_empty(*w, negation, limits.max_product);
  if (!extra || !*extra) return std::nullopt;
  return w;
}

}  // namespace mvltl::automata
