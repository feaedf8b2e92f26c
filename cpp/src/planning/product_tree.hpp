#pragma once
// Private to planning/: the product tree of TL-RRT* (node pool, positions, spatial index)
// and the workspace queries it needs. See tlrrt.cpp for the algorithm.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <unordered_map>
#include <utility>
#include <vector>

#include "mvltl/geometry/collision_checker.hpp"
#include "mvltl/geometry/labels.hpp"
#include "mvltl/planning/guide.hpp"
#include "mvltl/planning/product.hpp"

namespace mvltl::planning::detail {

using geometry::Point;

// A sampled position shared by all automaton states (one product node per (x, q)).
struct Position {
  Point x;
  std::uint64_t label = 0;
  int row = 0;  // the label's row of the tree's LabelViolations
};

// D_V(label, t) of the product's transitions t, one row per distinct label, each entry
// computed on first use: many positions share a label, so the rows are
// few, and one row is linear in the transitions (the dense |Q| x |Q| table per position it
// replaces took 22 s and gigabytes before the first iteration on 10,000-20,000 states).
class LabelViolations {
 public:
  explicit LabelViolations(const RelaxedProduct& product) : product_(product) {}
  int row(std::uint64_t label) {
    const auto [it, fresh] = ids_.emplace(label, static_cast<int>(labels_.size()));
    if (fresh) {
      labels_.push_back(label);
      rows_.emplace_back(static_cast<std::size_t>(product_.num_transitions()), kUnknown);
    }
    return it->second;
  }
  /// D_V(label of `row`, transition t) (>= 0: t exists).
  int at(int row, int t) {
    std::int8_t& v = rows_[static_cast<std::size_t>(row)][static_cast<std::size_t>(t)];
    if (v == kUnknown) v = static_cast<std::int8_t>(product_.transition_violation(labels_[static_cast<std::size_t>(row)], t));
    return v;
  }

 private:
  static constexpr std::int8_t kUnknown = -1;  // D_V <= 64 APs
  const RelaxedProduct& product_;
  std::unordered_map<std::uint64_t, int> ids_;
  std::vector<std::uint64_t> labels_;
  std::vector<std::vector<std::int8_t>> rows_;
};

// Segment facts computed once per pair of positions and reused for every automaton state.
struct SegmentInfo {
  bool free = false;
  double length = 0.0;
  std::vector<std::uint64_t> labels;  // label trace a -> b (first = L(a), last = L(b))
};

struct Node {
  int pos = 0;
  int q = 0;
  int parent = -1;
  Cost cost;
  std::vector<int> children;
};

// The workspace side shared by the trees.
struct World {
  const geometry::Workspace& ws;
  const geometry::CollisionChecker& checker;
  geometry::Labeler labeler;
  int dim;
  mutable RegionGuide guide;
  World(const geometry::Workspace& w, const geometry::CollisionChecker& c, std::vector<std::string> aps, double step)
      : ws(w), checker(c), labeler(w, std::move(aps)), dim(w.dimension), guide(w, checker, step) {}

  SegmentInfo segment(const Point& a, const Point& b) const {
    SegmentInfo s;
    s.length = (b - a).norm();
    s.free = checker.segment_free(a, b);
    if (s.free)
      for (const auto& span : labeler.trace(a, b)) s.labels.push_back(span.mask);
    return s;
  }
};

// Positions as nanoflann sees them (its dataset adaptor interface).
class PositionCloud {
 public:
  explicit PositionCloud(const std::vector<Position>& positions) : positions_(positions) {}
  std::size_t kdtree_get_point_count() const { return positions_.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return positions_[i].x[static_cast<Eigen::Index>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }

 private:
  const std::vector<Position>& positions_;
};

// A tree over the product: nodes owned by a vector, positions indexed by a nanoflann k-d tree
// (its dynamic, logarithmic variant: points are only ever added). A k-d tree on 2 or 3
// coordinates answers these queries 1.5-2.5x faster than OMPL's metric-space GNAT did.
class Tree {
 public:
  Tree(const World& world, const RelaxedProduct& product, const Objective& objective)
      : world_(world), product_(product), objective_(objective), violations_(product), cloud_(positions_),
        index_(world.dim, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10), kMaxPositions) {}
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;

  // O(log positions): nothing here depends on the automaton's size.
  int add_position(const Point& x) {
    const std::uint64_t label = world_.labeler.mask(x);
    positions_.push_back(Position{x, label, violations_.row(label)});
    by_pos_.emplace_back();
    const int id = static_cast<int>(positions_.size()) - 1;
    if (positions_.size() > kMaxPositions) throw std::length_error("planner: more than 2^26 positions in one tree");
    index_.addPoints(static_cast<std::uint32_t>(id), static_cast<std::uint32_t>(id));
    return id;
  }
  int add_node(int pos, int q, int parent, Cost cost) {
    nodes_.push_back(Node{pos, q, parent, cost, {}});
    const int id = static_cast<int>(nodes_.size()) - 1;
    auto& at = by_pos_[static_cast<std::size_t>(pos)];
    const auto it = std::lower_bound(at.begin(), at.end(), q, [](const auto& e, int v) { return e.first < v; });
    if (it != at.end() && it->first == q) it->second = id;
    else at.insert(it, {q, id});
    if (parent >= 0) nodes_[static_cast<std::size_t>(parent)].children.push_back(id);
    if (by_q_.empty()) {  // once per tree: O(|Q|)
      by_q_.resize(static_cast<std::size_t>(product_.num_states()));
      best_violation_.resize(static_cast<std::size_t>(product_.num_states()), std::numeric_limits<int>::max());
      frontier_.resize(best_violation_.size());
    }
    auto& in_q = by_q_[static_cast<std::size_t>(q)];
    if (in_q.empty()) {
      occupied_.insert(std::lower_bound(occupied_.begin(), occupied_.end(), q), q);
      ++epoch_;
    }
    in_q.push_back(id);
    note_violation(q, cost.violation, id);
    return id;
  }

  /// D_V(L(position p), transition t): the violation of leaving p on t (t exists: >= 0).
  int leave(int p, int t) { return violations_.at(positions_[static_cast<std::size_t>(p)].row, t); }

  /// The least violation of any node in automaton state q (costs only decrease, so a
  /// running minimum is exact); INT_MAX when q has no node.
  /// Nodes of state q with the least violation (may repeat a node; never stale).
  const std::vector<int>& frontier(int q) const { return frontier_[static_cast<std::size_t>(q)]; }
  int best_violation(int q) const {
    return static_cast<std::size_t>(q) < best_violation_.size() ? best_violation_[static_cast<std::size_t>(q)] : std::numeric_limits<int>::max();
  }

  /// The nearest position (ties by id: queries are deterministic).
  int nearest(const Point& x) const { return k_nearest(x, 2).front().first; }
  /// The at most `k` nearest positions within radius r, ordered by (distance, id): the
  /// k-nearest cap of RRT* keeps near sets small where biased sampling clusters nodes.
  std::vector<int> near(const Point& x, double r, std::size_t k) const {
    std::vector<int> out;
    for (const auto& [id, d2] : k_nearest(x, k))
      if (d2 <= r * r) out.push_back(id);
    return out;
  }

  const Position& position(int p) const { return positions_[static_cast<std::size_t>(p)]; }
  const Node& node(int n) const { return nodes_[static_cast<std::size_t>(n)]; }
  /// The node of (position, q), -1 when none. O(log nodes at the position).
  int node_at(int pos, int q) const {
    const auto& at = by_pos_[static_cast<std::size_t>(pos)];
    const auto it = std::lower_bound(at.begin(), at.end(), q, [](const auto& e, int v) { return e.first < v; });
    return it != at.end() && it->first == q ? it->second : -1;
  }
  /// The (q, node) pairs at a position, by increasing q.
  const std::vector<std::pair<int, int>>& nodes_at(int pos) const { return by_pos_[static_cast<std::size_t>(pos)]; }
  /// The automaton states that have nodes, increasing.
  const std::vector<int>& occupied() const { return occupied_; }
  /// Changes whenever a state gets its first node or a lower best_violation (what the biased
  /// sampler's choice of states depends on).
  std::uint64_t epoch() const { return epoch_; }
  const std::vector<int>& nodes_in(int q) const {
    static const std::vector<int> none;
    return static_cast<std::size_t>(q) < by_q_.size() ? by_q_[static_cast<std::size_t>(q)] : none;
  }
  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_positions() const { return positions_.size(); }

  // Moves node n under a new parent and updates the costs of its subtree.
  void reparent(int n, int parent, Cost cost) {
    Node& nd = nodes_[static_cast<std::size_t>(n)];
    auto& siblings = nodes_[static_cast<std::size_t>(nd.parent)].children;
    siblings.erase(std::find(siblings.begin(), siblings.end(), n));
    nd.parent = parent;
    nodes_[static_cast<std::size_t>(parent)].children.push_back(n);
    const Cost delta{cost.violation - nd.cost.violation, cost.length - nd.cost.length};
    std::vector<int> todo{n};
    while (!todo.empty()) {
      const int m = todo.back();
      todo.pop_back();
      Node& x = nodes_[static_cast<std::size_t>(m)];
      const int old_violation = x.cost.violation;
      x.cost = Cost{x.cost.violation + delta.violation, x.cost.length + delta.length};
      if (x.cost.violation != old_violation) note_violation(x.q, x.cost.violation, m);
      todo.insert(todo.end(), x.children.begin(), x.children.end());
    }
  }

  /// True when node n lies in the subtree of `ancestor` (re-parenting `ancestor` under n would
  /// make a cycle).
  bool descends(int n, int ancestor) const {
    for (int m = n; m >= 0; m = node(m).parent)
      if (m == ancestor) return true;
    return false;
  }

  std::vector<int> path_to(int n) const {
    std::vector<int> path;
    for (int m = n; m >= 0; m = node(m).parent) path.push_back(m);
    std::reverse(path.begin(), path.end());
    return path;
  }

 private:
  // (position id, squared distance) of the k nearest positions, ordered by (distance, id).
  std::vector<std::pair<int, double>> k_nearest(const Point& x, std::size_t k) const {
    k = std::min(k, positions_.size());
    std::vector<std::uint32_t> ids(k);
    std::vector<double> d2(k);
    nanoflann::KNNResultSet<double, std::uint32_t> result(k);
    result.init(ids.data(), d2.data());
    index_.findNeighbors(result, x.data(), nanoflann::SearchParams());
    std::vector<std::pair<int, double>> out(result.size());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {static_cast<int>(ids[i]), d2[i]};
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
      return a.second != b.second ? a.second < b.second : a.first < b.first;
    });
    return out;
  }
  void note_violation(int q, int v, int node) {
    auto& b = best_violation_[static_cast<std::size_t>(q)];
    auto& f = frontier_[static_cast<std::size_t>(q)];
    if (v < b) { b = v; f.clear(); ++epoch_; }
    if (v == b) f.push_back(node);
  }
  std::vector<int> best_violation_;
  std::vector<std::vector<int>> frontier_;  // per q: nodes whose violation is best_violation_[q]
  std::vector<int> occupied_;               // states with nodes, increasing
  std::uint64_t epoch_ = 0;


  const World& world_;
  const RelaxedProduct& product_;
  const Objective& objective_;
  std::vector<Position> positions_;
  LabelViolations violations_;
  std::vector<std::vector<std::pair<int, int>>> by_pos_;  // position -> (q, node), by increasing q
  std::vector<std::vector<int>> by_q_;
  std::vector<Node> nodes_;
  static constexpr std::size_t kMaxPositions = std::size_t{1} << 26;
  using Index = nanoflann::KDTreeSingleIndexDynamicAdaptor<nanoflann::L2_Simple_Adaptor<double, PositionCloud>,
                                                           PositionCloud, -1, std::uint32_t>;
  PositionCloud cloud_;
  Index index_;
};

}  // namespace mvltl::planning::detail
