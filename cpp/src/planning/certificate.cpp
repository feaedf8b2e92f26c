// The violation lower bound and the witness lasso (see certificate.hpp).
#include "mvltl/planning/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

#include "lasso_search.hpp"

namespace mvltl::planning {
namespace {

using geometry::Point;

// D_V(letter, t) for every transition t of the product (RelaxedProduct's sparse ids), one
// row per distinct letter: linear in the transitions, not |Q|^2 per letter.
class ViolationTable {
 public:
  explicit ViolationTable(const RelaxedProduct& product) : product_(product) {}
  int id(std::uint64_t letter) {
    auto [it, fresh] = ids_.emplace(letter, static_cast<int>(rows_.size()));
    if (fresh) {
      std::vector<int> row(static_cast<std::size_t>(product_.num_transitions()));
      for (int t = 0; t < product_.num_transitions(); ++t) row[static_cast<std::size_t>(t)] = product_.transition_violation(letter, t);
      rows_.push_back(std::move(row));
    }
    return it->second;
  }
  int at(int id, int t) const { return rows_[static_cast<std::size_t>(id)][static_cast<std::size_t>(t)]; }
  /// D_V(letter of `id`, q -> q), -1 without self-loop.
  int stay(int id, int q) const {
    const int t = product_.self_loop(q);
    return t < 0 ? -1 : at(id, t);
  }

 private:
  const RelaxedProduct& product_;
  std::map<std::uint64_t, int> ids_;
  std::vector<std::vector<int>> rows_;
};

struct UnionFind {
  std::vector<int> up;
  explicit UnionFind(std::size_t n) : up(n) { std::iota(up.begin(), up.end(), 0); }
  int find(int a) {
    while (up[static_cast<std::size_t>(a)] != a) a = up[static_cast<std::size_t>(a)] = up[static_cast<std::size_t>(up[static_cast<std::size_t>(a)])];
    return a;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) up[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);  // smallest id represents: deterministic
  }
};

// The letters a passable cell may carry: everything it surely has, plus any subset of the
// APs it holds on part of it.
std::vector<std::uint64_t> possible_letters(const Cell& c) {
  std::vector<std::uint64_t> out;
  const std::uint64_t mixed = c.label_mixed;
  std::uint64_t s = 0;
  do {
    out.push_back(c.label_in | s);
    s = (s - mixed) & mixed;  // next subset of `mixed`
  } while (s != 0);
  return out;
}

// The touching cells of each cell, as one array (offsets `first`, cell i's in
// [first[i], first[i + 1])), in the order of FreeSpace::touching().
struct Neighbours {
  std::vector<std::size_t> first;
  std::vector<int> cells;
  explicit Neighbours(const FreeSpace& space) : first(space.cells().size() + 1, 0), cells(2 * space.touching().size()) {
    for (const auto& [a, b] : space.touching()) ++first[static_cast<std::size_t>(a) + 1], ++first[static_cast<std::size_t>(b) + 1];
    for (std::size_t i = 0; i + 1 < first.size(); ++i) first[i + 1] += first[i];
    std::vector<std::size_t> at(first.begin(), first.end() - 1);
    for (const auto& [a, b] : space.touching()) {
      cells[at[static_cast<std::size_t>(a)]++] = b;
      cells[at[static_cast<std::size_t>(b)]++] = a;
    }
  }
};

}  // namespace

int ViolationBound::zone_of(int cell, std::uint64_t l) const {
  if (cell < 0 || static_cast<std::size_t>(cell) + 1 >= first.size()) return -1;
  for (std::size_t k = first[static_cast<std::size_t>(cell)]; k < first[static_cast<std::size_t>(cell) + 1]; ++k)
    if (letter[k] == l) return zone[k];
  return -1;
}

ViolationBound violation_lower_bound(const FreeSpace& space, const RelaxedProduct& product,
                                     const geometry::Labeler& labeler, const Point& start) {
  ViolationBound result;
  const auto& cells = space.cells();
  // Nodes (cell, letter), numbered cell by cell.
  std::vector<std::size_t>& first = result.first;
  std::vector<std::uint64_t>& letter = result.letter;
  first.assign(cells.size() + 1, 0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i].status != CellStatus::blocked)
      for (std::uint64_t l : possible_letters(cells[i])) letter.push_back(l);
    first[i + 1] = letter.size();
  }
  auto node_of = [&](int cell, std::uint64_t l) -> int {
    for (std::size_t k = first[static_cast<std::size_t>(cell)]; k < first[static_cast<std::size_t>(cell) + 1]; ++k)
      if (letter[k] == l) return static_cast<int>(k);
    return -1;
  };
  // Zones: same letter, touching cells.
  UnionFind zones(letter.size());
  for (const auto& [a, b] : space.touching())
    for (std::size_t k = first[static_cast<std::size_t>(a)]; k < first[static_cast<std::size_t>(a) + 1]; ++k)
      if (const int m = node_of(b, letter[k]); m >= 0) zones.join(static_cast<int>(k), m);
  std::vector<int>& zone_of = result.zone;
  zone_of.assign(letter.size(), -1);
  std::vector<std::uint64_t> zone_letter;
  for (std::size_t k = 0; k < letter.size(); ++k) {
    const int root = zones.find(static_cast<int>(k));
    if (zone_of[static_cast<std::size_t>(root)] < 0) {
      zone_of[static_cast<std::size_t>(root)] = static_cast<int>(zone_letter.size());
      zone_letter.push_back(letter[static_cast<std::size_t>(root)]);
    }
    zone_of[k] = zone_of[static_cast<std::size_t>(root)];
  }
  const int nz = static_cast<int>(zone_letter.size());
  result.zones = zone_letter.size();
  // Zone adjacency: the letters of one cell, and of touching cells.
  std::vector<std::vector<int>> adjacent(static_cast<std::size_t>(nz));
  auto link = [&](std::size_t a, std::size_t b) {
    const int za = zone_of[a], zb = zone_of[b];
    if (za == zb) return;
    adjacent[static_cast<std::size_t>(za)].push_back(zb);
    adjacent[static_cast<std::size_t>(zb)].push_back(za);
  };
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (std::size_t k = first[i]; k < first[i + 1]; ++k)
      for (std::size_t m = k + 1; m < first[i + 1]; ++m) link(k, m);
  for (const auto& [a, b] : space.touching())
    for (std::size_t k = first[static_cast<std::size_t>(a)]; k < first[static_cast<std::size_t>(a) + 1]; ++k)
      for (std::size_t m = first[static_cast<std::size_t>(b)]; m < first[static_cast<std::size_t>(b) + 1]; ++m) link(k, m);
  for (auto& adj : adjacent) {
    std::sort(adj.begin(), adj.end());
    adj.erase(std::unique(adj.begin(), adj.end()), adj.end());
  }
  // The start's zone: the start cell's node of the start's exact label.
  int start_zone = -1;
  const std::uint64_t start_label = labeler.mask(start);
  if (const int c = space.locate(start); c >= 0)
    if (const int k = node_of(c, start_label); k >= 0) start_zone = zone_of[static_cast<std::size_t>(k)];
  if (start_zone < 0) return result;  // the start is not free in the decomposition: no bound

  const int nq = product.num_states();
  // Product nodes are ints: a product beyond that (a huge automaton on a fine decomposition)
  // gets no bound rather than an overflow.
  if (static_cast<std::int64_t>(nz) * nq > std::numeric_limits<int>::max()) return result;
  ViolationTable table(product);
  std::vector<int> zone_row(static_cast<std::size_t>(nz));
  for (int z = 0; z < nz; ++z) zone_row[static_cast<std::size_t>(z)] = table.id(zone_letter[static_cast<std::size_t>(z)]);
  // Product node (z, q): in zone z, automaton in q, z's letter still to be read (once more,
  // possibly staying in z). Reading it on q -> q' costs D_V.
  auto succ = [&](int node, auto&& emit) {
    const int z = node / nq, q = node % nq;
    for (int t = product.first_transition(q); t < product.first_transition(q + 1); ++t) {
      const int q2 = product.target(t);
      const int v = table.at(zone_row[static_cast<std::size_t>(z)], t);
      if (v < 0 || (!product.relax() && v > 0)) continue;
      emit(z * nq + q2, Cost{v, 0.0});
      for (int z2 : adjacent[static_cast<std::size_t>(z)]) emit(z2 * nq + q2, Cost{v, 0.0});
    }
  };
  auto no_trivial = [](int) { return std::optional<Cost>(); };  // staying is a stutter edge here
  const Objective by_violation(std::nullopt);
  detail::LassoSearch search(nz * nq, by_violation, succ, no_trivial);
  const detail::Lasso lasso = search.solve({{start_zone * nq + product.nba().initial(), Cost{}}},
                                           [&](int node) { return product.accepting(node % nq); },
                                           [](int) { return false; }, 1.0, std::nullopt,
                                           std::numeric_limits<int>::max());
  if (lasso.found) {
    result.violation = lasso.cost.violation;
    result.accepting_zone = lasso.prefix.back() / nq;
    result.accepting_state = lasso.prefix.back() % nq;
  }
  result.computed = true;
  return result;
}

WitnessPath witness_lasso(const FreeSpace& space, const RelaxedProduct& product, const geometry::Labeler& labeler,
                          const geometry::CollisionChecker& checker, const Point& start, double step,
                          const Objective& objective, double suffix_weight, const ViolationBound& bound,
                          const std::function<bool()>& stop) {
  std::size_t polls = 0;
  auto poll = [&] {
    if (stop && (++polls & 1023) == 0 && stop()) throw DecompositionStopped();
  };
  const auto& cells = space.cells();
  const int nq = product.num_states();
  struct Edge { int to; double length; int inner; };  // inner: its trace in `traces`, -1: none crossed
  std::vector<Point> position{start};
  // A vertex's label, when known without the labeller: a point of a closed free cell that no
  // region crosses carries exactly the cell's label_in (every region misses the cell or holds
  // on all of it, and no obstacle reaches it).
  std::vector<std::uint64_t> label{0};
  std::vector<char> known{0};
  std::vector<std::pair<int, Edge>> arcs;  // (from, edge), in the order they are made
  // Label traces of the edges that cross labels inside; their violation in q' is computed
  // when read (O(labels)), not stored per automaton state (that was |edges| x |Q|).
  std::vector<std::vector<std::uint64_t>> traces;
  auto add_vertex = [&](const Point& p, std::optional<std::uint64_t> l) {
    position.push_back(p);
    label.push_back(l.value_or(0));
    known.push_back(l.has_value());
    return static_cast<int>(position.size()) - 1;
  };
  auto constant = [&](int cell) -> std::optional<std::uint64_t> {
    const Cell& c = cells[static_cast<std::size_t>(cell)];
    if (c.status != CellStatus::free || c.label_mixed != 0) return std::nullopt;
    return c.label_in;
  };
  // A straight piece of free space, cut into edges of at most one step. `l`: its label when
  // it lies in one label-constant cell (or two touching ones: they have the same label).
  std::vector<std::uint64_t> trace;
  auto add_segment = [&](int a, int b, std::optional<std::uint64_t> l) {
    const Point pa = position[static_cast<std::size_t>(a)], pb = position[static_cast<std::size_t>(b)];
    const double length = (pb - pa).norm();
    if (length <= 1e-12) return;
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / step - 1e-9)));
    int from = a;
    for (int k = 1; k <= pieces; ++k) {
      const int to = k == pieces ? b : add_vertex(pa + (pb - pa) * (static_cast<double>(k) / pieces), l);
      const Point& x = position[static_cast<std::size_t>(from)];
      const Point& y = position[static_cast<std::size_t>(to)];
      int inner = -1;
      if (!l) {
        trace.clear();
        for (const auto& span : labeler.trace(x, y)) trace.push_back(span.mask);
        if (trace.size() > 2) {
          traces.push_back(trace);
          inner = static_cast<int>(traces.size()) - 1;
        }
      }
      const double len = (y - x).norm();
      arcs.push_back({from, {to, len, inner}});
      arcs.push_back({to, {from, len, inner}});  // the same labels crossed the other way
      from = to;
    }
  };
  std::vector<int> vertex_of(cells.size(), -1);
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (cells[i].status == CellStatus::free) vertex_of[i] = add_vertex(space.centre(static_cast<int>(i)), constant(static_cast<int>(i)));
  // Face neighbours: centre to centre when that segment passes through the shared face
  // (each half then lies in one closed free cell), else through the face's centre.
  for (const auto& [a, b] : space.touching()) {
    poll();
    const int va = vertex_of[static_cast<std::size_t>(a)], vb = vertex_of[static_cast<std::size_t>(b)];
    if (va < 0 || vb < 0 || !space.face_adjacent(a, b)) continue;
    const Point ca = position[static_cast<std::size_t>(va)], cb = position[static_cast<std::size_t>(vb)];
    const Point f = space.face_centre(a, b);
    const Cell& x = cells[static_cast<std::size_t>(a)];
    const Cell& y = cells[static_cast<std::size_t>(b)];
    bool through = true;
    int axis = 0;
    for (int k = 0; k < space.dimension(); ++k)
      if (std::max(x.lo[k], y.lo[k]) == std::min(x.hi[k], y.hi[k])) axis = k;
    const double t = (f[axis] - ca[axis]) / (cb[axis] - ca[axis]);
    const Point p = ca + t * (cb - ca);
    for (int k = 0; k < space.dimension() && through; ++k) {
      if (k == axis) continue;
      std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      lo[k] = std::max(x.lo[k], y.lo[k]);
      hi[k] = std::min(x.hi[k], y.hi[k]);
      through = p[k] >= space.point(lo)[k] - 1e-12 && p[k] <= space.point(hi)[k] + 1e-12;
    }
    const std::optional<std::uint64_t> la = constant(a), lb = constant(b);
    if (through) {
      add_segment(va, vb, la && lb ? la : std::nullopt);
    } else {
      const int vf = add_vertex(f, la ? la : lb);
      add_segment(va, vf, la);
      add_segment(vf, vb, lb);
    }
  }
  // The start joins the free cells around it by checked straight segments.
  if (const int sc = space.locate(start); sc >= 0) {
    const Neighbours neighbours(space);
    std::vector<int> ring{sc}, seen{sc};
    bool joined = false;
    for (int round = 0; round < 3 && !joined; ++round) {
      std::vector<int> next;
      for (int c : ring) {
        const int v = vertex_of[static_cast<std::size_t>(c)];
        if (v >= 0 && checker.segment_free(start, position[static_cast<std::size_t>(v)])) {
          add_segment(0, v, std::nullopt);
          joined = true;
        }
        for (std::size_t k = neighbours.first[static_cast<std::size_t>(c)]; k < neighbours.first[static_cast<std::size_t>(c) + 1]; ++k) {
          const int m = neighbours.cells[k];
          if (std::find(seen.begin(), seen.end(), m) == seen.end()) { seen.push_back(m); next.push_back(m); }
        }
      }
      ring = std::move(next);
    }
  }
  // The edges of each vertex in the order they were made (the search's ties depend on it).
  std::vector<std::size_t> first_edge(position.size() + 1, 0);
  for (const auto& arc : arcs) ++first_edge[static_cast<std::size_t>(arc.first) + 1];
  for (std::size_t v = 0; v < position.size(); ++v) first_edge[v + 1] += first_edge[v];
  std::vector<Edge> edges(arcs.size());
  {
    std::vector<std::size_t> at(first_edge.begin(), first_edge.end() - 1);
    for (const auto& arc : arcs) edges[at[static_cast<std::size_t>(arc.first)]++] = arc.second;
    std::vector<std::pair<int, Edge>>().swap(arcs);
  }

  if (static_cast<std::int64_t>(position.size()) * nq > std::numeric_limits<int>::max()) return {};  // see above
  ViolationTable table(product);
  std::vector<int> row(position.size());
  for (std::size_t v = 0; v < position.size(); ++v) {
    if (!known[v]) label[v] = labeler.mask(position[v]);
    row[v] = table.id(label[v]);
  }
  // Product node (v, q): the planner's node (x_v, q); an edge reads L(x_v) on q -> q', then
  // the labels it crosses on q' (RelaxedProduct::edge_violation).
  auto succ = [&](int node, auto&& emit) {
    poll();
    const int v = node / nq, q = node % nq;
    for (std::size_t k = first_edge[static_cast<std::size_t>(v)]; k < first_edge[static_cast<std::size_t>(v) + 1]; ++k) {
      const Edge& e = edges[k];
      for (int t = product.first_transition(q); t < product.first_transition(q + 1); ++t) {
        const int q2 = product.target(t);
        const int first = table.at(row[static_cast<std::size_t>(v)], t);
        const int inner = e.inner < 0 ? 0 : product.crossing_violation(traces[static_cast<std::size_t>(e.inner)], q2);
        if (first < 0 || inner < 0 || (!product.relax() && first + inner > 0)) continue;
        emit(e.to * nq + q2, Cost{first + inner, e.length});
      }
    }
  };
  auto trivial = [&](int node) -> std::optional<Cost> {  // stay put on a self-loop
    const int v = node / nq, q = node % nq;
    const int d = table.stay(row[static_cast<std::size_t>(v)], q);
    if (d < 0 || (!product.relax() && d > 0)) return std::nullopt;
    return Cost{d, 0.0};
  };
  detail::LassoSearch search(static_cast<int>(position.size()) * nq, objective, succ, trivial);
  constexpr int kMaxCycleSearches = 24;  // candidates are tried cheapest prefix first
  // Where the abstraction accepts most cheaply, the roadmap most likely does too.
  auto in_bound_zone = [&](int node) {
    const int v = node / nq;
    return node % nq == bound.accepting_state &&
           bound.zone_of(space.locate(position[static_cast<std::size_t>(v)]), label[static_cast<std::size_t>(v)]) ==
               bound.accepting_zone;
  };
  const detail::Lasso lasso = search.solve({{product.nba().initial(), Cost{}}},
                                           [&](int node) { return product.accepting(node % nq); }, in_bound_zone,
                                           suffix_weight, bound.violation, kMaxCycleSearches);
  WitnessPath out;
  if (!lasso.found) return out;
  auto to_path = [&](const std::vector<int>& nodes) {
    std::vector<PathNode> path;
    for (int n : nodes) path.push_back({position[static_cast<std::size_t>(n / nq)], n % nq, label[static_cast<std::size_t>(n / nq)]});
    return path;
  };
  out.prefix = to_path(lasso.prefix);
  out.suffix = to_path(lasso.cycle);
  out.cost = lasso.cost;
  return out;
}

}  // namespace mvltl::planning
