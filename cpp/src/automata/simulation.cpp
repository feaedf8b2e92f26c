#include "simulation.hpp"

namespace mvltl::automata::detail {

std::vector<std::vector<char>> direct_simulation(const MarkedEdges& edges, std::vector<std::vector<char>> start) {
  const std::size_t n = edges.size();
  std::vector<std::vector<char>> sim = start.empty() ? std::vector<std::vector<char>>(n, std::vector<char>(n, 1)) : std::move(start);
  auto covered = [&](std::size_t p, std::size_t q) {
    for (const MarkedEdge& pe : edges[p]) {
      Guard cover;
      for (const MarkedEdge& qe : edges[q])
        if ((pe.marks & ~qe.marks) == 0 && sim[static_cast<std::size_t>(pe.dst)][static_cast<std::size_t>(qe.dst)])
          cover = cover | qe.guard;
      if (!pe.guard.implies(cover)) return false;
    }
    return true;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t q = 0; q < n; ++q)
        if (p != q && sim[p][q] && !covered(p, q)) {
          sim[p][q] = 0;
          changed = true;
        }
  }
  return sim;
}

std::vector<int> simulation_classes(const std::vector<std::vector<char>>& sim) {
  std::vector<int> rep(sim.size());
  for (std::size_t p = 0; p < sim.size(); ++p) {
    rep[p] = static_cast<int>(p);
    for (std::size_t q = 0; q < p; ++q)
      if (sim[p][q] && sim[q][p]) {
        rep[p] = rep[q];
        break;
      }
  }
  return rep;
}

bool little_brother(const std::vector<MarkedEdge>& out, std::size_t e, const std::vector<std::vector<char>>& sim) {
  const MarkedEdge& x = out[e];
  const auto d = static_cast<std::size_t>(x.dst);
  // The letters of x that siblings offer, with at least x's marks, toward states strictly
  // simulating x's target: x is not needed when they are all of x's letters.
  Guard cover;
  for (std::size_t o = 0; o < out.size(); ++o) {
    if (o == e) continue;
    const MarkedEdge& y = out[o];
    const auto od = static_cast<std::size_t>(y.dst);
    if (sim[d][od] && !sim[od][d] && (x.marks & ~y.marks) == 0) {
      if (x.guard.implies(y.guard)) return true;
      cover = cover | y.guard;
    }
  }
  return !cover.is_false() && x.guard.implies(cover);
}

}  // namespace mvltl::automata::detail
