#include "mvltl/planning/guide.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace mvltl::planning {

RegionGuide::RegionGuide(const geometry::Workspace& ws, const geometry::CollisionChecker& checker, double step)
    : ws_(ws) {
  // Cells of a quarter step (a guided target is half a step away), 20..100 per axis in 2D,
  // 10..30 in 3D: building the grid is then a few thousand collision checks.
  const int lo = ws.dimension == 2 ? 20 : 10, hi = ws.dimension == 2 ? 100 : 30;
  for (int k = 0; k < ws.dimension; ++k) {
    const double extent = ws.bounds.max[k] - ws.bounds.min[k];
    n_[k] = std::clamp(static_cast<int>(std::ceil(extent / (0.25 * step))), lo, hi);
    size_[k] = extent / n_[k];
  }
  free_.assign(static_cast<std::size_t>(n_[0] * n_[1] * n_[2]), 0);
  for (int c = 0; c < static_cast<int>(free_.size()); ++c) free_[static_cast<std::size_t>(c)] = checker.point_free(centre_of(c));
}

int RegionGuide::cell_of(const geometry::Point& p) const {
  int idx[3] = {0, 0, 0};
  for (int k = 0; k < ws_.dimension; ++k)
    idx[k] = std::clamp(static_cast<int>(std::floor((p[k] - ws_.bounds.min[k]) / size_[k])), 0, n_[k] - 1);
  return idx[0] + n_[0] * (idx[1] + n_[1] * idx[2]);
}

geometry::Point RegionGuide::centre_of(int cell) const {
  const int idx[3] = {cell % n_[0], (cell / n_[0]) % n_[1], cell / (n_[0] * n_[1])};
  geometry::Point p = geometry::Point::Zero();
  for (int k = 0; k < ws_.dimension; ++k) p[k] = ws_.bounds.min[k] + (idx[k] + 0.5) * size_[k];
  return p;
}

void RegionGuide::neighbours(int cell, std::vector<int>& out) const {
  out.clear();
  const int idx[3] = {cell % n_[0], (cell / n_[0]) % n_[1], cell / (n_[0] * n_[1])};
  for (int k = 0; k < ws_.dimension; ++k)
    for (int d : {-1, 1}) {
      int j[3] = {idx[0], idx[1], idx[2]};
      j[k] += d;
      if (j[k] < 0 || j[k] >= n_[k]) continue;
      out.push_back(j[0] + n_[0] * (j[1] + n_[1] * j[2]));
    }
}

const std::vector<int>& RegionGuide::field(const std::string& region) {
  for (const auto& [name, f] : fields_)
    if (name == region) return f;
  std::vector<int> dist(free_.size(), -1);
  std::deque<int> todo;
  if (const auto* r = ws_.find_region(region)) {
    for (int c = 0; c < static_cast<int>(free_.size()); ++c)
      if (free_[static_cast<std::size_t>(c)] && geometry::contains(r->shape, centre_of(c))) {
        dist[static_cast<std::size_t>(c)] = 0;
        todo.push_back(c);
      }
  }
  std::vector<int> nb;
  while (!todo.empty()) {
    const int c = todo.front();
    todo.pop_front();
    neighbours(c, nb);
    for (int m : nb)
      if (free_[static_cast<std::size_t>(m)] && dist[static_cast<std::size_t>(m)] < 0) {
        dist[static_cast<std::size_t>(m)] = dist[static_cast<std::size_t>(c)] + 1;
        todo.push_back(m);
      }
  }
  fields_.emplace_back(region, std::move(dist));
  return fields_.back().second;
}

int RegionGuide::distance(const geometry::Point& p, const std::string& region) {
  return field(region)[static_cast<std::size_t>(cell_of(p))];
}

std::optional<geometry::Point> RegionGuide::toward(const geometry::Point& from, const std::string& region, double distance,
                                                   std::mt19937_64& rng) {
  const std::vector<int>& f = field(region);
  int c = cell_of(from);
  if (f[static_cast<std::size_t>(c)] < 0) {
    // `from` may sit in a cell whose centre is blocked: start from a free neighbour.
    std::vector<int> nb;
    neighbours(c, nb);
    int best = -1;
    for (int m : nb)
      if (f[static_cast<std::size_t>(m)] >= 0 && (best < 0 || f[static_cast<std::size_t>(m)] < f[static_cast<std::size_t>(best)])) best = m;
    if (best < 0) return std::nullopt;
    c = best;
  }
  double min_size = size_[0];
  for (int k = 1; k < ws_.dimension; ++k) min_size = std::min(min_size, size_[k]);
  const int steps = std::max(1, static_cast<int>(std::ceil(distance / min_size)));
  std::vector<int> nb;
  for (int s = 0; s < steps && f[static_cast<std::size_t>(c)] > 0; ++s) {
    neighbours(c, nb);
    for (int m : nb)
      if (f[static_cast<std::size_t>(m)] >= 0 && f[static_cast<std::size_t>(m)] < f[static_cast<std::size_t>(c)]) {
        c = m;
        break;
      }
  }
  geometry::Point p = centre_of(c);
  std::normal_distribution<double> noise(0.0, 0.5 * min_size);
  for (int k = 0; k < ws_.dimension; ++k)
    p[k] = std::clamp(p[k] + noise(rng), ws_.bounds.min[k], ws_.bounds.max[k]);
  return p;
}

}  // namespace mvltl::planning
