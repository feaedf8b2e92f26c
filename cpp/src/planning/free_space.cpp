// Adaptive cell decomposition of the free configuration space (see free_space.hpp).
#include "mvltl/planning/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mvltl::planning {
namespace {

using geometry::Point;
using geometry::Shape;
using geometry::ShapeKind;

// The thinnest width of a convex shape (over the workspace's axes; exact for boxes, discs,
// cylinders; for polygons the least height over an edge).
double min_width(const Shape& s) {
  double w = std::numeric_limits<double>::infinity();
  switch (s.kind) {
    case ShapeKind::box:
      for (int k = 0; k < s.dimension; ++k) w = std::min(w, s.max[k] - s.min[k]);
      return w;
    case ShapeKind::sphere: return 2 * s.radius;
    case ShapeKind::cylinder: return std::min(2 * s.radius, s.zmax - s.zmin);
    case ShapeKind::polygon: {
      const auto& v = s.vertices;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const Eigen::Vector2d e = (v[(i + 1) % v.size()] - v[i]).normalized();
        double h = 0;
        for (const auto& u : v) h = std::max(h, std::abs(e.x() * (u.y() - v[i].y()) - e.y() * (u.x() - v[i].x())));
        w = std::min(w, h);
      }
      return s.dimension == 3 ? std::min(w, s.zmax - s.zmin) : w;
    }
  }
  return w;
}

// Two obstacles make a passage through a cell when their directions from its centre are more
// than 60 degrees apart (at the mouth of a door both jambs lie ahead, about 90 degrees apart);
// an obstacle and a face of the bounds only when more than 90 degrees apart (a box standing on
// the floor is at exactly 90 degrees from it, and makes no passage with it).
constexpr double kApartObstacles = 0.5;
constexpr double kApartBounds = -1e-9;

}  // namespace

// What a cell inherits from its parent: the constraints still undecided there.
// `coarse`: the cell side at which a cell with that constraint alone stops splitting.
struct FreeSpace::Task {
  struct Obstacle { const Shape* shape; double coarse; };  // undecided, or clear but near
  struct Region { int bit; const Shape* shape; double coarse; };
  std::vector<Obstacle> obstacles;
  std::vector<Region> regions;
  std::uint64_t label_in = 0;
};

FreeSpace::FreeSpace(const geometry::Workspace& ws, const std::vector<std::string>& aps, const FreeSpaceOptions& options)
    : dim_(ws.dimension), options_(options) {
  if (aps.size() > 64) throw std::invalid_argument("free space: more than 64 APs");
  build(ws, aps);
  find_touching();
}

Point FreeSpace::point(const std::int64_t (&lattice)[3]) const {
  Point p = Point::Zero();
  for (int k = 0; k < dim_; ++k) p[k] = origin_[k] + static_cast<double>(lattice[k]) * unit_[k];
  return p;
}

Point FreeSpace::centre(int cell) const {
  const Cell& c = cells_[static_cast<std::size_t>(cell)];
  return 0.5 * (point(c.lo) + point(c.hi));
}

bool FreeSpace::face_adjacent(int a, int b) const {
  const Cell& x = cells_[static_cast<std::size_t>(a)];
  const Cell& y = cells_[static_cast<std::size_t>(b)];
  int contact = 0;
  for (int k = 0; k < dim_; ++k) {
    const std::int64_t lo = std::max(x.lo[k], y.lo[k]), hi = std::min(x.hi[k], y.hi[k]);
    if (hi < lo) return false;
    if (hi == lo) ++contact;
  }
  return contact == 1;
}

Point FreeSpace::face_centre(int a, int b) const {
  const Cell& x = cells_[static_cast<std::size_t>(a)];
  const Cell& y = cells_[static_cast<std::size_t>(b)];
  std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int k = 0; k < dim_; ++k) {
    lo[k] = std::max(x.lo[k], y.lo[k]);
    hi[k] = std::min(x.hi[k], y.hi[k]);
  }
  return 0.5 * (point(lo) + point(hi));
}

void FreeSpace::build(const geometry::Workspace& ws, const std::vector<std::string>& aps) {
  double extent[3] = {0, 0, 0}, longest = 0, shortest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < dim_; ++k) {
    extent[k] = ws.bounds.max[k] - ws.bounds.min[k];
    longest = std::max(longest, extent[k]);
    shortest = std::min(shortest, extent[k]);
  }
  if (!(shortest > 0) || !std::isfinite(longest)) throw std::invalid_argument("free space: degenerate bounds");
  const double resolution = options_.resolution > 0 ? options_.resolution : longest / (dim_ == 2 ? 1024.0 : 512.0);
  // Root cells: about cubes (a 10 x 10 x 4 world has 3 x 3 x 1 of them).
  std::int64_t roots[3] = {1, 1, 1};
  double root_side = 0;
  for (int k = 0; k < dim_; ++k) {
    roots[k] = std::max<std::int64_t>(1, std::llround(extent[k] / shortest));
    root_side = std::max(root_side, extent[k] / static_cast<double>(roots[k]));
  }
  depth_ = std::clamp(static_cast<int>(std::ceil(std::log2(root_side / resolution))), 0, 24);
  const std::int64_t steps = std::int64_t{1} << depth_;
  unit_max_ = 0;
  for (int k = 0; k < dim_; ++k) {
    origin_[k] = ws.bounds.min[k];
    unit_[k] = extent[k] / static_cast<double>(roots[k] * steps);
    unit_max_ = std::max(unit_max_, unit_[k]);
  }
  const double r = ws.robot_radius;
  const double eps = 1e-9 * longest;
  // A third of an inflated obstacle's width keeps a face-connected chain of blocked cells
  // across it; a quarter of a region's width puts cell centres inside it.
  auto coarse = [&](double automatic) { return std::max(options_.coarse > 0 ? options_.coarse : automatic, unit_max_); };
  Task top;
  coarse_ = coarse(longest);
  for (const auto& o : ws.obstacles) {
    top.obstacles.push_back({&o, coarse((2 * r + min_width(o)) / 3.0)});
    coarse_ = std::min(coarse_, top.obstacles.back().coarse);
  }
  for (std::size_t i = 0; i < aps.size(); ++i)
    if (const auto* region = ws.find_region(aps[i]))
      top.regions.push_back({static_cast<int>(i), &region->shape, coarse(min_width(region->shape) / 4.0)});

  const std::int64_t limit[3] = {roots[0] * steps, dim_ > 1 ? roots[1] * steps : 1, dim_ > 2 ? roots[2] * steps : 0};
  const int corners = 1 << dim_;
  std::vector<Point> corner(static_cast<std::size_t>(corners));

  // Depth-first: classify the cell against what its parent left undecided; split or stop.
  auto refine = [&](auto&& self, int node, const Task& parent) -> void {
    TreeNode& tn = nodes_[static_cast<std::size_t>(node)];
    std::int64_t lo[3], hi[3];
    std::copy(tn.lo, tn.lo + 3, lo);
    std::copy(tn.hi, tn.hi + 3, hi);
    const Point plo = point(lo), phi = point(hi);
    const Point c = 0.5 * (plo + phi);
    double rho = 0, side = 0;
    for (int k = 0; k < dim_; ++k) {
      rho += 0.25 * (phi[k] - plo[k]) * (phi[k] - plo[k]);
      side = std::max(side, phi[k] - plo[k]);
    }
    rho = std::sqrt(rho);
    for (int m = 0; m < corners; ++m) {
      Point p = Point::Zero();
      for (int k = 0; k < dim_; ++k) p[k] = (m >> k & 1) ? phi[k] : plo[k];
      corner[static_cast<std::size_t>(m)] = p;
    }
    Cell cell;
    std::copy(lo, lo + 3, cell.lo);
    std::copy(hi, hi + 3, cell.hi);
    Task task;
    task.label_in = parent.label_in;
    bool blocked = false;
    std::size_t undecided = 0;
    std::vector<Point> toward;  // per relevant obstacle: unit direction to it (0 from inside)
    std::vector<double> clear;  // and the centre's clearance from it (< 0: inside its inflation)
    std::size_t seen = 0;
    for (const auto& o : parent.obstacles) {
      if (options_.stop && (++seen & 4095) == 0 && options_.stop()) throw DecompositionStopped();
      const Point nearest = geometry::closest_point(*o.shape, c);
      const double d = (nearest - c).norm() - r;
      if (d > rho + side + eps) continue;  // clear of o, and not even near
      toward.push_back(d + r > 0 ? Point((nearest - c) / (d + r)) : Point(Point::Zero()));
      clear.push_back(d);
      if (d > rho + eps) {                 // clear of o but within a cell side of it
        task.obstacles.push_back(o);
        continue;
      }
      bool inside = true;
      for (int m = 0; m < corners && inside; ++m) inside = geometry::distance(*o.shape, corner[static_cast<std::size_t>(m)]) <= r;
      if (inside) { blocked = true; break; }
      task.obstacles.push_back(o);
      ++undecided;
    }
    auto make_leaf = [&](CellStatus status) {
      cell.status = status;
      cell.label_in = task.label_in;
      for (const auto& region : task.regions) cell.label_mixed |= std::uint64_t{1} << region.bit;
      nodes_[static_cast<std::size_t>(node)].leaf = static_cast<int>(cells_.size());
      cells_.push_back(cell);
    };
    if (blocked) {
      make_leaf(CellStatus::blocked);
      return;
    }
    for (const auto& region : parent.regions) {
      if (geometry::distance(*region.shape, c) > rho + eps) continue;  // the cell misses the region
      bool inside = true;
      for (int m = 0; m < corners && inside; ++m) inside = geometry::contains(*region.shape, corner[static_cast<std::size_t>(m)]);
      if (inside) task.label_in |= std::uint64_t{1} << region.bit;
      else task.regions.push_back(region);
    }
    // A passage may run through the cell: two obstacles near it on either side of it, or an
    // obstacle opposite a face of the bounds within a cell side (kApart*). Obstacles side by
    // side (a wall of boxes) do not make one, and their cells stop at the coarse size.
    // A passage is resolved once cells of a third of its width fit in it (free cells then run
    // along its middle): its cells split no further than that. Quadratic in the obstacles near
    // the cell, so only asked where it decides (a cell at or below the coarse size): a large
    // cell of a world of 100 000 obstacles splits anyway (it spent 30 s here).
    auto passage = [&] {
      std::vector<Point> sides = toward;
      std::vector<double> side_clear = clear;
      for (int k = 0; k < dim_; ++k) {
        const double below = c[k] - origin_[k], above = origin_[k] + static_cast<double>(limit[k]) * unit_[k] - c[k];
        if (below - 0.5 * (phi[k] - plo[k]) <= side) sides.push_back(-Point::Unit(k)), side_clear.push_back(below);
        if (above - 0.5 * (phi[k] - plo[k]) <= side) sides.push_back(Point::Unit(k)), side_clear.push_back(above);
      }
      double passage_width = std::numeric_limits<double>::infinity();
      for (std::size_t a = 0; a < toward.size(); ++a) {
        if (options_.stop && (a & 1023) == 1023 && options_.stop()) throw DecompositionStopped();
        for (std::size_t b = a + 1; b < sides.size(); ++b)
          if (toward[a].dot(sides[b]) < (b < toward.size() ? kApartObstacles : kApartBounds))
            passage_width = std::min(passage_width, clear[a] + side_clear[b]);
      }
      return std::isfinite(passage_width) &&
             (options_.resolve_passages ? side > std::max(passage_width, 0.0) / 3 : passage_width <= 0);
    };
    const bool goal_at_wall = options_.resolve_passages && undecided > 0 && !task.regions.empty();
    double alone = std::numeric_limits<double>::infinity();  // the stop size of lone constraints
    for (const auto& o : task.obstacles) alone = std::min(alone, o.coarse);
    for (const auto& region : task.regions) alone = std::min(alone, region.coarse);
    const bool finest = hi[0] - lo[0] <= 1;
    const bool constrained = !task.obstacles.empty() || !task.regions.empty();
    if (!constrained || finest || side <= resolution * (1 + 1e-9) || (!goal_at_wall && side <= alone && !passage())) {
      make_leaf(undecided == 0 ? CellStatus::free : CellStatus::mixed);
      return;
    }
    const int first = static_cast<int>(nodes_.size());
    const int children = 1 << dim_;
    if (options_.stop && (nodes_.size() & 1023) < static_cast<std::size_t>(children) && options_.stop())
      throw DecompositionStopped();
    if (nodes_.size() + static_cast<std::size_t>(children) > options_.max_nodes) {
      std::ostringstream msg;
      msg << "the certificate's free-space decomposition needs more than " << options_.max_nodes
          << " cells at a resolution of " << resolution << " m (planner.bound_resolution"
          << (options_.resolution > 0 ? "" : ", here its default: the longest side / " + std::to_string(dim_ == 2 ? 1024 : 512))
          << "); use a coarser bound_resolution, or certify: false";
      throw std::invalid_argument(msg.str());
    }
    nodes_[static_cast<std::size_t>(node)].first_child = first;
    nodes_[static_cast<std::size_t>(node)].num_children = children;
    for (int m = 0; m < children; ++m) {
      TreeNode child;
      for (int k = 0; k < 3; ++k) {
        const std::int64_t mid = (lo[k] + hi[k]) / 2;
        const bool upper = k < dim_ && (m >> k & 1);
        child.lo[k] = k < dim_ ? (upper ? mid : lo[k]) : 0;
        child.hi[k] = k < dim_ ? (upper ? hi[k] : mid) : 0;
      }
      nodes_.push_back(child);
    }
    for (int m = 0; m < children; ++m) self(self, first + m, task);
  };

  for (std::int64_t iz = 0; iz < (dim_ == 3 ? roots[2] : 1); ++iz)
    for (std::int64_t iy = 0; iy < roots[1]; ++iy)
      for (std::int64_t ix = 0; ix < roots[0]; ++ix) {
        TreeNode root;
        const std::int64_t idx[3] = {ix, iy, iz};
        for (int k = 0; k < 3; ++k) {
          root.lo[k] = k < dim_ ? idx[k] * steps : 0;
          root.hi[k] = k < dim_ ? (idx[k] + 1) * steps : 0;
        }
        roots_.push_back(static_cast<int>(nodes_.size()));
        nodes_.push_back(root);
        refine(refine, roots_.back(), top);
      }
}

template <class Visit>
void FreeSpace::query(int node, const std::int64_t (&lo)[3], const std::int64_t (&hi)[3], Visit&& visit) const {
  const TreeNode& tn = nodes_[static_cast<std::size_t>(node)];
  for (int k = 0; k < dim_; ++k)
    if (tn.hi[k] < lo[k] || hi[k] < tn.lo[k]) return;
  if (tn.first_child < 0) {
    visit(tn.leaf);
    return;
  }
  for (int m = 0; m < tn.num_children; ++m) query(tn.first_child + m, lo, hi, visit);
}

void FreeSpace::find_touching() {
  for (int i = 0; i < static_cast<int>(cells_.size()); ++i) {
    if (options_.stop && (i & 1023) == 1023 && options_.stop()) throw DecompositionStopped();
    const Cell& c = cells_[static_cast<std::size_t>(i)];
    if (c.status == CellStatus::blocked) continue;
    for (int root : roots_)
      query(root, c.lo, c.hi, [&](int j) {
        if (j > i && cells_[static_cast<std::size_t>(j)].status != CellStatus::blocked) touching_.emplace_back(i, j);
      });
  }
}

int FreeSpace::locate(const Point& p) const {
  std::int64_t idx[3] = {0, 0, 0};
  for (int k = 0; k < dim_; ++k) {
    const double t = (p[k] - origin_[k]) / unit_[k];
    if (!std::isfinite(t)) return -1;
    idx[k] = static_cast<std::int64_t>(std::floor(t));
  }
  for (int root : roots_) {
    const TreeNode* tn = &nodes_[static_cast<std::size_t>(root)];
    auto inside = [&](const TreeNode& n) {
      for (int k = 0; k < dim_; ++k)
        if (idx[k] < n.lo[k] || idx[k] > n.hi[k] || (idx[k] == n.hi[k] && n.hi[k] != nodes_[static_cast<std::size_t>(root)].hi[k]))
          return false;
      return true;
    };
    if (!inside(*tn)) continue;
    while (tn->first_child >= 0) {
      const TreeNode* next = nullptr;
      for (int m = 0; m < tn->num_children && !next; ++m)
        if (inside(nodes_[static_cast<std::size_t>(tn->first_child + m)])) next = &nodes_[static_cast<std::size_t>(tn->first_child + m)];
      if (!next) return -1;
      tn = next;
    }
    return tn->leaf;
  }
  return -1;
}

}  // namespace mvltl::planning
