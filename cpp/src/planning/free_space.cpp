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
// A cell lists the obstacles near it for its children when they are at most this many.
constexpr std::size_t kListLimit = 64;

}  // namespace

// Refines cells depth first. A cell's status, labels and split follow from the cell and the
// regions its parent left undecided (`slot` holds those; a cell writes its own into slot + 1
// for its children): the obstacles near it come from the index, not from its parent, so a
// leaf may be refined again later (refine_passages). Scratch vectors are reused by every cell.
struct FreeSpace::Refiner {
  FreeSpace& fs;
  std::vector<std::vector<int>> regions;  // per slot: indices into fs.regions_ still undecided
  std::vector<std::uint64_t> label_in;    // per slot: the APs that hold on the whole cell
  std::vector<Point> toward, sides;       // per obstacle near the cell: unit direction to it (0 from inside)
  std::vector<double> clear, side_clear;  // and the centre's clearance from it (< 0: inside its inflation)
  std::vector<std::vector<int>> listed;   // per slot: obstacles whose grown box overlaps the cell's near box
  std::vector<char> has_list;             // per slot: whether `listed` holds them (else: ask the index)
  std::size_t seen = 0;

  explicit Refiner(FreeSpace& f)
      : fs(f), regions(static_cast<std::size_t>(f.depth_) + 3), label_in(static_cast<std::size_t>(f.depth_) + 3, 0),
        listed(static_cast<std::size_t>(f.depth_) + 3), has_list(static_cast<std::size_t>(f.depth_) + 3, 0) {}

  void poll() const {
    if (fs.options_.stop && fs.options_.stop()) throw DecompositionStopped();
  }

  // The narrowest passage through the cell (see below), +inf without one.
  double passage_width(const Point& c, const Point& plo, const Point& phi, double side) {
    sides.assign(toward.begin(), toward.end());
    side_clear.assign(clear.begin(), clear.end());
    for (int k = 0; k < fs.dim_; ++k) {
      const double below = c[k] - fs.origin_[k];
      const double above = fs.origin_[k] + static_cast<double>(fs.limit_[k]) * fs.unit_[k] - c[k];
      if (below - 0.5 * (phi[k] - plo[k]) <= side) sides.push_back(-Point::Unit(k)), side_clear.push_back(below);
      if (above - 0.5 * (phi[k] - plo[k]) <= side) sides.push_back(Point::Unit(k)), side_clear.push_back(above);
    }
    double width = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < toward.size(); ++a) {
      if (fs.options_.stop && (a & 1023) == 1023) poll();
      for (std::size_t b = a + 1; b < sides.size(); ++b)
        if (toward[a].dot(sides[b]) < (b < toward.size() ? kApartObstacles : kApartBounds))
          width = std::min(width, clear[a] + side_clear[b]);
    }
    return width;
  }

  void make_leaf(int node, CellStatus status, std::uint64_t in, std::uint64_t mixed, bool splits_for_passages) {
    TreeNode& tn = fs.nodes_[static_cast<std::size_t>(node)];
    Cell cell;
    std::copy(tn.lo, tn.lo + 3, cell.lo);
    std::copy(tn.hi, tn.hi + 3, cell.hi);
    cell.status = status;
    cell.label_in = in;
    cell.label_mixed = mixed;
    tn.leaf = static_cast<int>(fs.cells_.size());
    tn.splits_for_passages = splits_for_passages;
    fs.cells_.push_back(cell);
  }

  // The obstacles whose grown box overlaps `near` into listed[slot + 1]: from the parent's
  // list when it has one (a child's near box lies in its parent's), else from the index, up to
  // `limit` of them. False when there were more (the list is then incomplete).
  bool candidates(std::size_t slot, const geometry::Aabb& near, std::size_t limit) {
    std::vector<int>& out = listed[slot + 1];
    out.clear();
    if (has_list[slot]) {
      for (int id : listed[slot])
        if (overlaps(fs.grown_[static_cast<std::size_t>(id)], near)) out.push_back(id);
      return true;
    }
    return !fs.obstacle_index_.any_overlapping(near, [&](std::size_t id) {
      out.push_back(static_cast<int>(id));
      return out.size() > limit;
    });
  }
  bool overlaps(const geometry::Aabb& a, const geometry::Aabb& b) const {
    for (int k = 0; k < fs.dim_; ++k)
      if (a.max[k] < b.min[k] || a.min[k] > b.max[k]) return false;
    return true;
  }
  bool contains(const geometry::Aabb& outer, const geometry::Aabb& inner) const {
    for (int k = 0; k < fs.dim_; ++k)
      if (inner.min[k] < outer.min[k] || inner.max[k] > outer.max[k]) return false;
    return true;
  }

  void refine(int node, std::size_t slot) {
    const int dim = fs.dim_;
    std::int64_t lo[3], hi[3];
    {
      const TreeNode& tn = fs.nodes_[static_cast<std::size_t>(node)];
      std::copy(tn.lo, tn.lo + 3, lo);
      std::copy(tn.hi, tn.hi + 3, hi);
    }
    const Point plo = fs.point(lo), phi = fs.point(hi);
    const Point c = 0.5 * (plo + phi);
    double rho = 0, side = 0;
    for (int k = 0; k < dim; ++k) {
      rho += 0.25 * (phi[k] - plo[k]) * (phi[k] - plo[k]);
      side = std::max(side, phi[k] - plo[k]);
    }
    rho = std::sqrt(rho);
    const int corners = 1 << dim;
    Point corner[8];
    for (int m = 0; m < corners; ++m) {
      corner[m] = Point::Zero();
      for (int k = 0; k < dim; ++k) corner[m][k] = (m >> k & 1) ? phi[k] : plo[k];
    }
    const double r = fs.radius_, eps = fs.eps_;
    const bool finest = hi[0] - lo[0] <= 1;
    const bool smallest = finest || side <= fs.resolution_ * (1 + 1e-9);
    // Obstacles near the cell: the centre within a cell side (plus half diagonal) of their
    // inflation; their grown boxes overlap `near`.
    const geometry::Aabb box{plo, phi};
    geometry::Aabb near{c, c};
    for (int k = 0; k < dim; ++k) near.min[k] -= rho + side + eps, near.max[k] += rho + side + eps;
    auto distance_to = [&](const Shape& shape, Point* nearest) {
      *nearest = geometry::closest_point(shape, c);
      return (*nearest - c).norm() - r;
    };
    auto splits_for = [&](int id) {  // near the cell and wanting smaller cells
      const Obstacle& o = fs.obstacles_[static_cast<std::size_t>(id)];
      Point nearest;
      return o.coarse < side && distance_to(o.shape, &nearest) <= rho + side + eps;
    };
    // Blocked: every corner within the radius of one obstacle (its grown box then contains
    // the cell).
    auto blocks = [&](int id) {
      const Shape& shape = fs.obstacles_[static_cast<std::size_t>(id)].shape;
      bool inside = true;
      for (int m = 0; m < corners && inside; ++m) inside = geometry::distance(shape, corner[m]) <= r;
      return inside;
    };
    // A large cell that the index shows must split (one obstacle near it wants smaller cells)
    // splits without listing the obstacles near it (the large cells of a world of 10^5
    // obstacles); any other lists them for its children.
    bool blocked = false, split_early = false;
    has_list[slot + 1] = candidates(slot, near, kListLimit);
    if (has_list[slot + 1]) {
      for (int id : listed[slot + 1])
        if (contains(fs.grown_[static_cast<std::size_t>(id)], box) && blocks(id)) {
          blocked = true;
          break;
        }
    } else {
      fs.obstacle_index_.containing(box, [&](std::size_t id) { blocked = blocked || blocks(static_cast<int>(id)); });
      if (!blocked && !smallest)
        split_early = fs.obstacle_index_.any_overlapping(near, [&](std::size_t id) { return splits_for(static_cast<int>(id)); });
      if (!blocked && !split_early) has_list[slot + 1] = candidates(slot, near, std::numeric_limits<std::size_t>::max());
    }
    if (blocked) {
      make_leaf(node, CellStatus::blocked, label_in[slot], 0, false);
      return;
    }
    std::vector<int>& mine = regions[slot + 1];
    mine.clear();
    label_in[slot + 1] = label_in[slot];
    for (int k : regions[slot]) {
      const Region& region = fs.regions_[static_cast<std::size_t>(k)];
      if (geometry::distance(region.shape, c) > rho + eps) continue;  // the cell misses the region
      bool inside = true;
      for (int m = 0; m < corners && inside; ++m) inside = geometry::contains(region.shape, corner[m]);
      if (inside) label_in[slot + 1] |= std::uint64_t{1} << region.bit;
      else mine.push_back(k);
    }
    if (split_early) {
      split(node, lo, hi, slot + 1);
      return;
    }
    if (!smallest) {  // a constraint near the cell that wants smaller cells splits it
      bool splits = false;
      for (int k : mine) splits = splits || fs.regions_[static_cast<std::size_t>(k)].coarse < side;
      for (std::size_t i = 0; i < listed[slot + 1].size() && !splits; ++i) splits = splits_for(listed[slot + 1][i]);
      if (splits) {
        split(node, lo, hi, slot + 1);
        return;
      }
    }
    toward.clear();
    clear.clear();
    std::size_t undecided = 0;
    double alone = std::numeric_limits<double>::infinity();  // the stop size of lone constraints
    std::vector<int>& near_ones = listed[slot + 1];
    std::size_t kept = 0;
    for (int id : near_ones) {
      if (fs.options_.stop && (++seen & 4095) == 0) poll();
      const Obstacle& o = fs.obstacles_[static_cast<std::size_t>(id)];
      Point nearest;
      const double d = distance_to(o.shape, &nearest);
      if (d > rho + side + eps) continue;  // clear of o, and not even near
      near_ones[kept++] = id;               // (what the children inherit)
      toward.push_back(d + r > 0 ? Point((nearest - c) / (d + r)) : Point(Point::Zero()));
      clear.push_back(d);
      alone = std::min(alone, o.coarse);
      if (d <= rho + eps) ++undecided;  // (not blocking, or the cell would be blocked)
    }
    near_ones.resize(kept);
    for (int k : mine) alone = std::min(alone, fs.regions_[static_cast<std::size_t>(k)].coarse);
    const bool constrained = !toward.empty() || !mine.empty();
    // A passage may run through the cell: two obstacles near it on either side of it, or an
    // obstacle opposite a face of the bounds within a cell side (kApart*). Obstacles side by
    // side (a wall of boxes) do not make one, and their cells stop at the coarse size. A
    // passage is resolved once cells of a third of its width fit in it (free cells then run
    // along its middle); the lower bound only needs overlapping inflations (width <= 0) split.
    // Quadratic in the obstacles near the cell, so only asked where it decides.
    bool leaf = !constrained || smallest;
    bool splits_for_passages = false;
    if (!leaf && side <= alone) {
      const double width = passage_width(c, plo, phi, side);
      const bool resolve = std::isfinite(width) && side > std::max(width, 0.0) / 3;
      const bool goal_at_wall = undecided > 0 && !mine.empty();
      leaf = fs.options_.resolve_passages ? !goal_at_wall && !resolve : !(std::isfinite(width) && width <= 0);
      splits_for_passages = leaf && !fs.options_.resolve_passages && (goal_at_wall || resolve);
    }
    if (leaf) {
      std::uint64_t mixed = 0;
      for (int k : mine) mixed |= std::uint64_t{1} << fs.regions_[static_cast<std::size_t>(k)].bit;
      make_leaf(node, undecided == 0 ? CellStatus::free : CellStatus::mixed, label_in[slot + 1], mixed, splits_for_passages);
      return;
    }
    split(node, lo, hi, slot + 1);
  }

  void split(int node, const std::int64_t (&lo)[3], const std::int64_t (&hi)[3], std::size_t child_slot) {
    const int dim = fs.dim_;
    const int first = static_cast<int>(fs.nodes_.size());
    const int children = 1 << dim;
    if (fs.options_.stop && (fs.nodes_.size() & 1023) < static_cast<std::size_t>(children)) poll();
    if (fs.nodes_.size() + static_cast<std::size_t>(children) > fs.options_.max_nodes) {
      std::ostringstream msg;
      msg << "the certificate's free-space decomposition needs more than " << fs.options_.max_nodes
          << " cells at a resolution of " << fs.resolution_ << " m (planner.bound_resolution"
          << (fs.options_.resolution > 0 ? "" : ", here its default: the longest side / " + std::to_string(dim == 2 ? 1024 : 512))
          << "); use a coarser bound_resolution, or certify: false";
      throw std::invalid_argument(msg.str());
    }
    TreeNode& tn = fs.nodes_[static_cast<std::size_t>(node)];
    tn.first_child = first;
    tn.num_children = children;
    tn.leaf = -1;
    tn.splits_for_passages = false;
    for (int m = 0; m < children; ++m) {
      TreeNode child;
      for (int k = 0; k < 3; ++k) {
        const std::int64_t mid = (lo[k] + hi[k]) / 2;
        const bool upper = k < dim && (m >> k & 1);
        child.lo[k] = k < dim ? (upper ? mid : lo[k]) : 0;
        child.hi[k] = k < dim ? (upper ? hi[k] : mid) : 0;
      }
      fs.nodes_.push_back(child);
    }
    for (int m = 0; m < children; ++m) refine(first + m, child_slot);
  }
};

FreeSpace::FreeSpace(const geometry::Workspace& ws, const std::vector<std::string>& aps, const FreeSpaceOptions& options)
    : dim_(ws.dimension), options_(options) {
  if (aps.size() > 64) throw std::invalid_argument("free space: more than 64 APs");
  set_up(ws, aps);
  Refiner refiner(*this);
  for (std::size_t k = 0; k < regions_.size(); ++k) refiner.regions[0].push_back(static_cast<int>(k));
  for (int root : roots_) refiner.refine(root, 0);
  find_touching();
}

void FreeSpace::refine_passages(const std::function<bool()>& stop) {
  if (options_.resolve_passages) return;
  options_.resolve_passages = true;
  options_.stop = stop;
  Refiner refiner(*this);
  const std::size_t built = nodes_.size();
  bool changed = false;
  for (std::size_t n = 0; n < built; ++n) {
    const TreeNode& tn = nodes_[n];
    if (tn.first_child >= 0 || !tn.splits_for_passages) continue;
    // The leaf's own undecided regions are what its children inherit; classifying it again
    // from them gives it the same status and labels, and now its split.
    const Cell& cell = cells_[static_cast<std::size_t>(tn.leaf)];
    refiner.label_in[0] = cell.label_in;
    refiner.has_list[0] = false;
    refiner.regions[0].clear();
    for (std::size_t k = 0; k < regions_.size(); ++k)
      if (cell.label_mixed >> regions_[k].bit & 1) refiner.regions[0].push_back(static_cast<int>(k));
    const std::size_t before = nodes_.size();
    refiner.refine(static_cast<int>(n), 0);
    changed = changed || nodes_.size() != before;
  }
  if (!changed) return;
  renumber_leaves();
  touching_.clear();
  find_touching();
}

// Leaves in depth-first order (the order of a decomposition built in one pass); cells left
// behind by a split are dropped.
void FreeSpace::renumber_leaves() {
  std::vector<Cell> cells;
  cells.reserve(cells_.size());
  std::vector<int> stack;
  for (int root : roots_) {
    stack.push_back(root);
    while (!stack.empty()) {
      TreeNode& tn = nodes_[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      if (tn.first_child < 0) {
        cells.push_back(cells_[static_cast<std::size_t>(tn.leaf)]);
        tn.leaf = static_cast<int>(cells.size()) - 1;
        continue;
      }
      for (int m = tn.num_children - 1; m >= 0; --m) stack.push_back(tn.first_child + m);
    }
  }
  cells_ = std::move(cells);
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

void FreeSpace::set_up(const geometry::Workspace& ws, const std::vector<std::string>& aps) {
  double extent[3] = {0, 0, 0}, longest = 0, shortest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < dim_; ++k) {
    extent[k] = ws.bounds.max[k] - ws.bounds.min[k];
    longest = std::max(longest, extent[k]);
    shortest = std::min(shortest, extent[k]);
  }
  if (!(shortest > 0) || !std::isfinite(longest)) throw std::invalid_argument("free space: degenerate bounds");
  resolution_ = options_.resolution > 0 ? options_.resolution : longest / (dim_ == 2 ? 1024.0 : 512.0);
  // Root cells: about cubes (a 10 x 10 x 4 world has 3 x 3 x 1 of them).
  std::int64_t roots[3] = {1, 1, 1};
  double root_side = 0;
  for (int k = 0; k < dim_; ++k) {
    roots[k] = std::max<std::int64_t>(1, std::llround(extent[k] / shortest));
    root_side = std::max(root_side, extent[k] / static_cast<double>(roots[k]));
  }
  depth_ = std::clamp(static_cast<int>(std::ceil(std::log2(root_side / resolution_))), 0, 24);
  const std::int64_t steps = std::int64_t{1} << depth_;
  unit_max_ = 0;
  for (int k = 0; k < dim_; ++k) {
    origin_[k] = ws.bounds.min[k];
    unit_[k] = extent[k] / static_cast<double>(roots[k] * steps);
    unit_max_ = std::max(unit_max_, unit_[k]);
  }
  radius_ = ws.robot_radius;
  eps_ = 1e-9 * longest;
  // A third of an inflated obstacle's width keeps a face-connected chain of blocked cells
  // across it; a quarter of a region's width puts cell centres inside it.
  auto coarse = [&](double automatic) { return std::max(options_.coarse > 0 ? options_.coarse : automatic, unit_max_); };
  coarse_ = coarse(longest);
  std::vector<geometry::Aabb> grown;
  obstacles_.reserve(ws.obstacles.size());
  grown.reserve(ws.obstacles.size());
  for (const auto& o : ws.obstacles) {
    obstacles_.push_back({o, coarse((2 * radius_ + min_width(o)) / 3.0)});
    coarse_ = std::min(coarse_, obstacles_.back().coarse);
    geometry::Aabb box = geometry::bounding_box(o);
    for (int k = 0; k < dim_; ++k) box.min[k] -= radius_ + eps_, box.max[k] += radius_ + eps_;
    grown.push_back(box);
  }
  obstacle_index_ = geometry::BoxTree(grown, dim_);
  grown_ = std::move(grown);
  for (std::size_t i = 0; i < aps.size(); ++i)
    if (const auto* region = ws.find_region(aps[i]))
      regions_.push_back({static_cast<int>(i), region->shape, coarse(min_width(region->shape) / 4.0)});

  limit_[0] = roots[0] * steps;
  limit_[1] = dim_ > 1 ? roots[1] * steps : 1;
  limit_[2] = dim_ > 2 ? roots[2] * steps : 0;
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
      }
}

// Touching pairs by descending pairs of touching nodes (the leaves of two touching nodes can
// only touch across their shared boundary): the work follows the pairs, not the cells times
// the depth. Then sorted by (i, j) in linear time.
void FreeSpace::find_touching() {
  std::vector<std::pair<int, int>> found;
  auto touch = [&](const TreeNode& a, const TreeNode& b) {
    for (int k = 0; k < dim_; ++k)
      if (a.hi[k] < b.lo[k] || b.hi[k] < a.lo[k]) return false;
    return true;
  };
  auto blocked_leaf = [&](const TreeNode& n) {
    return n.first_child < 0 && cells_[static_cast<std::size_t>(n.leaf)].status == CellStatus::blocked;
  };
  auto between = [&](auto&& self, int a, int b) -> void {
    const TreeNode& x = nodes_[static_cast<std::size_t>(a)];
    const TreeNode& y = nodes_[static_cast<std::size_t>(b)];
    if (blocked_leaf(x) || blocked_leaf(y)) return;
    if (x.first_child < 0 && y.first_child < 0) {
      found.emplace_back(std::min(x.leaf, y.leaf), std::max(x.leaf, y.leaf));
      if (options_.stop && (found.size() & 4095) == 0 && options_.stop()) throw DecompositionStopped();
      return;
    }
    if (y.first_child < 0 || (x.first_child >= 0 && x.hi[0] - x.lo[0] >= y.hi[0] - y.lo[0])) {
      for (int m = 0; m < x.num_children; ++m)
        if (touch(nodes_[static_cast<std::size_t>(x.first_child + m)], y)) self(self, x.first_child + m, b);
    } else {
      for (int m = 0; m < y.num_children; ++m)
        if (touch(x, nodes_[static_cast<std::size_t>(y.first_child + m)])) self(self, a, y.first_child + m);
    }
  };
  auto within = [&](auto&& self, int n) -> void {
    const TreeNode& tn = nodes_[static_cast<std::size_t>(n)];
    if (tn.first_child < 0) return;
    for (int m = 0; m < tn.num_children; ++m) self(self, tn.first_child + m);
    for (int m = 0; m < tn.num_children; ++m)
      for (int l = m + 1; l < tn.num_children; ++l) between(between, tn.first_child + m, tn.first_child + l);
  };
  for (std::size_t i = 0; i < roots_.size(); ++i) {
    within(within, roots_[i]);
    for (std::size_t j = i + 1; j < roots_.size(); ++j)
      if (touch(nodes_[static_cast<std::size_t>(roots_[i])], nodes_[static_cast<std::size_t>(roots_[j])]))
        between(between, roots_[i], roots_[j]);
  }
  // Counting sort by the first cell, then each cell's few partners.
  std::vector<std::size_t> start(cells_.size() + 1, 0);
  for (const auto& [i, j] : found) ++start[static_cast<std::size_t>(i) + 1];
  for (std::size_t i = 0; i < cells_.size(); ++i) start[i + 1] += start[i];
  touching_.resize(found.size());
  {
    std::vector<std::size_t> at(start.begin(), start.end() - 1);
    for (const auto& p : found) touching_[at[static_cast<std::size_t>(p.first)]++] = p;
  }
  for (std::size_t i = 0; i < cells_.size(); ++i)
    std::sort(touching_.begin() + static_cast<long>(start[i]), touching_.begin() + static_cast<long>(start[i + 1]));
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
