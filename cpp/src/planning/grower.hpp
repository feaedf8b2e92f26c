#pragma once
// Private to planning/: one TL-RRT* tree growing toward target automaton states (sampling,
// steering, choose-parent, rewiring), and the automaton distances that guide it.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "mvltl/spec/spec.hpp"
#include "product_tree.hpp"

namespace mvltl::planning::detail {

// Can a robot centre satisfy some cube of q -> q' in this workspace? A cube is possible when
// no obstacle label must hold and the regions it requires pairwise overlap (bounding boxes:
// conservative). Steering toward transitions no point can enable is what makes the
// automaton-only distance useless (q0 -> accept on "l1 & l2 & l3 & l4" is one transition).
inline std::function<bool(int, int)> geometric_feasibility(const RelaxedProduct& product, const geometry::Workspace& ws) {
  const auto& aps = product.nba().aps();
  std::vector<std::optional<geometry::Aabb>> box(aps.size());
  std::vector<bool> obstacle(aps.size(), false);
  for (std::size_t i = 0; i < aps.size(); ++i) {
    if (const auto* r = ws.find_region(aps[i])) box[i] = geometry::bounding_box(r->shape);
    obstacle[i] = aps[i] == ws.obstacle_label && !box[i];
  }
  auto overlap = [&](const geometry::Aabb& a, const geometry::Aabb& b) {
    for (int k = 0; k < ws.dimension; ++k)
      if (a.max[k] < b.min[k] || b.max[k] < a.min[k]) return false;
    return true;
  };
  return [&product, box, obstacle, overlap](int q, int q2) {
    for (const auto& cube : product.guard(q, q2).cubes()) {
      bool ok = true;
      std::vector<std::size_t> req;
      for (std::size_t i = 0; i < box.size() && ok; ++i) {
        if (!(cube.pos >> i & 1)) continue;
        if (obstacle[i] || !box[i]) ok = false;
        else req.push_back(i);
      }
      for (std::size_t a = 0; a < req.size() && ok; ++a)
        for (std::size_t b = a + 1; b < req.size() && ok; ++b) ok = overlap(*box[req[a]], *box[req[b]]);
      if (ok) return true;
    }
    return false;
  };
}

// Distances to `targets` over geometrically possible transitions; where that leaves a state
// without a route (an infeasible task), the plain automaton distance (plus a penalty) is used.
inline std::vector<int> guiding_distances(const RelaxedProduct& product, const std::vector<bool>& targets,
                                   const std::function<bool(int, int)>& feasible) {
  std::vector<int> d = product.distances_to(targets, feasible);
  const std::vector<int> plain = product.distances_to(targets);
  const int n = product.num_states();
  for (std::size_t q = 0; q < d.size(); ++q)
    if (d[q] < 0 && plain[q] >= 0) d[q] = plain[q] + n;
  return d;
}

// A segment from a near position to the new point, checked on first use.
struct LazySegment {
  bool checked = false;
  bool usable = false;     // collision-free and of positive length
  SegmentInfo info;
  // Violation of the labels crossed inside, read in q' (-1: invalid); computed per q' asked
  // (O(labels crossed)), not for every automaton state.
  int inner(const RelaxedProduct& product, int q2) const { return product.crossing_violation(info.labels, q2); }
};

// One TL-RRT* tree growing toward automaton states with distance 0 in `target_dist`.
class Grower {
 public:
  Grower(const World& world, const RelaxedProduct& product, const Objective& objective,
         const spec::PlannerOptions& opt, std::mt19937_64& rng, std::vector<int> target_dist,
         std::function<bool(int, int)> feasible)
      : world_(world), product_(product), objective_(objective), opt_(opt), rng_(rng),
        target_dist_(std::move(target_dist)), feasible_(std::move(feasible)), tree_(world, product, objective) {
    goal_bias_ = opt.goal_bias;
    const Point lo = world.ws.bounds.min, hi = world.ws.bounds.max;
    double volume = 1.0;
    for (int i = 0; i < world.dim; ++i) volume *= std::max(hi[i] - lo[i], 1e-9);
    const double d = world.dim;
    const double unit_ball = world.dim == 2 ? M_PI : 4.0 / 3.0 * M_PI;
    gamma_ = opt.rewire_factor * 2.0 * std::pow((1.0 + 1.0 / d) * volume / unit_ball, 1.0 / d);
  }

  Tree& tree() { return tree_; }
  int root(const Point& x, int q) {
    const int p = tree_.add_position(x);
    return tree_.add_node(p, q, -1, Cost{});
  }

  /// One iteration: sample, steer, connect in every automaton state, rewire.
  /// Returns the new nodes.
  std::vector<int> iterate() {
    Point from, target;
    if (!sample(from, target)) return {};
    const Point x_new = steer(from, target);
    if (!world_.checker.point_free(x_new)) return {};
    return connect(x_new);
  }

  /// Adds `x` (if collision-free) connected from near nodes; used to close the suffix too.
  /// `via`: a position that is a parent candidate too (the previous point of a seeded chain).
  std::vector<int> connect(const Point& x_new, int via = -1) {
    const std::size_t n = tree_.num_positions() + 1;
    const double radius = std::min(gamma_ * std::pow(std::log(static_cast<double>(n)) / static_cast<double>(n), 1.0 / world_.dim), step());
    // k-nearest RRT*: k = e (1 + 1/d) log n (Karaman & Frazzoli 2011), also within the radius.
    const auto k = static_cast<std::size_t>(std::ceil(M_E * (1.0 + 1.0 / world_.dim) * std::log(static_cast<double>(n)))) + 1;
    std::vector<int> near = tree_.near(x_new, std::max(radius, 1e-9), k);
    const int nearest = tree_.nearest(x_new);
    // A point already in the tree adds nothing (and exact duplicates would make the k-nearest
    // set, hence the plan, depend on the index's internal order).
    if ((tree_.position(nearest).x - x_new).norm() < 1e-9) return {};
    for (int extra : {nearest, via})
      if (extra >= 0 && std::find(near.begin(), near.end(), extra) == near.end() &&
          (tree_.position(extra).x - x_new).norm() <= step() + 1e-9)
        near.push_back(extra);
    // Segments are checked lazily (collision and label trace are most of an iteration's
    // cost): candidates are visited in order of a lower bound of their cost (the labels
    // crossed inside a segment only add violation), and a segment is checked only when
    // its candidate could still win.
    std::vector<LazySegment> in(near.size());
    auto ensure = [&](std::size_t i) -> const LazySegment& {
      LazySegment& l = in[i];
      if (l.checked) return l;
      l.checked = true;
      l.info = world_.segment(tree_.position(near[i]).x, x_new);
      l.usable = l.info.free && l.info.length > 1e-12;
      return l;
    };
    std::vector<double> length(near.size());
    for (std::size_t i = 0; i < near.size(); ++i) length[i] = (tree_.position(near[i]).x - x_new).norm();
    // The product edges into x_new: from each node (near position, q) along each transition
    // q -> q' (the successors of the near nodes' states, not all |Q|^2
    // pairs), grouped by q' and, within q', in the order (near position, q).
    edges_in_.clear();
    for (std::size_t i = 0; i < near.size(); ++i) {
      if (length[i] <= 1e-12) continue;
      for (const auto& [q, v] : tree_.nodes_at(near[i]))
        for (int t = product_.first_transition(q); t < product_.first_transition(q + 1); ++t) {
          const int first = tree_.leave(near[i], t);
          if (!product_.relax() && first > 0) continue;
          edges_in_.push_back({product_.target(t), static_cast<int>(i), v, first});
        }
    }
    const std::vector<EdgeIn>& entries = group_by_target(edges_in_);
    struct Candidate { Cost bound; std::size_t i; int node; int first; };
    std::vector<std::pair<int, std::pair<int, Cost>>> chosen;  // q -> (parent, cost)
    std::vector<Candidate> cands;
    for (std::size_t g = 0; g < entries.size();) {
      const int q2 = entries[g].q2;
      cands.clear();
      for (; g < entries.size() && entries[g].q2 == q2;) {
        // All nodes at one position share the segment (its collision check and crossed
        // labels): only the cheapest of them can be the parent through it.
        const int near_index = entries[g].i;
        const auto i = static_cast<std::size_t>(near_index);
        Candidate best_here{Cost{}, i, -1, 0};
        for (; g < entries.size() && entries[g].q2 == q2 && entries[g].i == near_index; ++g) {
          const int v = entries[g].node, first = entries[g].violation;
          const Cost bound = tree_.node(v).cost + Cost{first, length[i]};
          if (best_here.node < 0 || objective_.less(bound, best_here.bound) ||
              (!objective_.less(best_here.bound, bound) && v < best_here.node))
            best_here = {bound, i, v, first};
        }
        cands.push_back(best_here);
      }
      // A heap: usually only the first few candidates are popped.
      auto worse = [&](const Candidate& x, const Candidate& y) {
        if (objective_.less(y.bound, x.bound)) return true;
        if (objective_.less(x.bound, y.bound)) return false;
        return x.node > y.node;
      };
      std::make_heap(cands.begin(), cands.end(), worse);
      int best_parent = -1;
      Cost best;
      while (!cands.empty()) {
        std::pop_heap(cands.begin(), cands.end(), worse);
        const Candidate c = cands.back();
        cands.pop_back();
        if (best_parent >= 0 && !objective_.less(c.bound, best)) break;
        const LazySegment& seg = ensure(c.i);
        if (!seg.usable) continue;
        const int mid = seg.inner(product_, q2);
        if (mid < 0 || (!product_.relax() && mid > 0)) continue;
        const Cost cost = c.bound + Cost{mid, 0.0};
        if (best_parent < 0 || objective_.less(cost, best)) { best_parent = c.node; best = cost; }
      }
      if (best_parent >= 0) chosen.push_back({q2, {best_parent, best}});
    }
    if (chosen.empty()) return {};
    const int pos = tree_.add_position(x_new);
    std::vector<int> added;
    for (auto& [q2, pc] : chosen) added.push_back(tree_.add_node(pos, q2, pc.first, pc.second));
    rewire(pos, added, near, length, ensure);
    return added;
  }

  double step() const { return *opt_.step; }

  /// Seeds the tree with a path from the position `from`: each point joins from the previous
  /// one (and its near positions), so the tree holds the path at no more than its cost.
  /// Returns the position of the last point (-1 when a point could not be joined).
  int add_chain(int from, const std::vector<Point>& points) {
    for (const Point& x : points) {
      const int nearest = tree_.nearest(x);
      if ((tree_.position(nearest).x - x).norm() < 1e-9) {  // a position of the tree (a path may revisit one)
        join(from, nearest);
        from = nearest;
        continue;
      }
      const std::vector<int> added = connect(x, from);
      if (added.empty()) return -1;
      from = tree_.node(added.front()).pos;
    }
    return from;
  }

 private:
  // Nodes at position `to` reached from those at `from` by the straight segment: added where
  // `to` has no node of that automaton state yet, re-parented where cheaper.
  void join(int from, int to) {
    const SegmentInfo seg = world_.segment(tree_.position(from).x, tree_.position(to).x);
    if (!seg.free || seg.length <= 1e-12) return;
    // Transitions out of the nodes at `from`, grouped by q' (increasing), each group in
    // increasing q: the order of the loops over all state pairs this replaces.
    edges_in_.clear();
    for (const auto& [q, v] : tree_.nodes_at(from))
      for (int t = product_.first_transition(q); t < product_.first_transition(q + 1); ++t)
        if (const auto violation = product_.edge_violation(seg.labels, q, product_.target(t)))
          edges_in_.push_back({product_.target(t), 0, v, *violation});
    const std::vector<EdgeIn>& entries = group_by_target(edges_in_);
    for (std::size_t g = 0; g < entries.size();) {
      const int q2 = entries[g].q2;
      int parent = -1;
      Cost best;
      for (; g < entries.size() && entries[g].q2 == q2; ++g) {  // costs read now: a reparent above may change them
        const Cost c = tree_.node(entries[g].node).cost + Cost{entries[g].violation, seg.length};
        if (parent < 0 || objective_.less(c, best)) parent = entries[g].node, best = c;
      }
      const int w = tree_.node_at(to, q2);
      if (w < 0) tree_.add_node(to, q2, parent, best);
      else if (w != parent && objective_.less(best, tree_.node(w).cost) && !tree_.descends(parent, w)) tree_.reparent(w, parent, best);
    }
  }

  // Biased sampling (TL-RRT*): with probability goal_bias, grow from a node whose automaton
  // state is closest to the target toward a region its next transition's guard requires.
  bool sample(Point& from, Point& target) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    if (u01(rng_) < goal_bias_ && biased(from, target, u01(rng_) < kLeastViolationShare)) return true;
    target = uniform_point();
    from = tree_.position(tree_.nearest(target)).x;
    return true;
  }

  // The most promising automaton states: those not dominated in (least violation so far,
  // distance to the target). With `least`, the one of least violation (the first feasible plan
  // comes from it), unless no free route leads from its nodes to the region it needs; else one
  // of them at random. Least violation alone would keep pushing at a sealed goal forever;
  // distance alone would spread violation (in the relaxed product every state is reached at
  // once, by violating).
  bool biased(Point& from, Point& target, bool least) {
    const std::vector<int>& pareto = pareto_states();
    if (pareto.empty()) return false;
    int best_q = pareto[std::uniform_int_distribution<std::size_t>(0, pareto.size() - 1)(rng_)];
    if (least)
      for (int q : pareto)
        if (tree_.best_violation(q) < tree_.best_violation(best_q)) best_q = q;
    std::vector<int> closer;
    for (int q2 : product_.successors(best_q))
      if (q2 != best_q && target_dist_[static_cast<std::size_t>(q2)] >= 0 &&
          target_dist_[static_cast<std::size_t>(q2)] < target_dist_[static_cast<std::size_t>(best_q)] && feasible_(best_q, q2))
        closer.push_back(q2);
    if (closer.empty())  // an infeasible task: any step closer, paying violation
      for (int q2 : product_.successors(best_q))
        if (q2 != best_q && target_dist_[static_cast<std::size_t>(q2)] >= 0 &&
            target_dist_[static_cast<std::size_t>(q2)] < target_dist_[static_cast<std::size_t>(best_q)])
          closer.push_back(q2);
    if (closer.empty()) return false;
    const int q2 = closer[std::uniform_int_distribution<std::size_t>(0, closer.size() - 1)(rng_)];
    // Regions named positively by some cube of the guard.
    std::vector<std::size_t> regions;
    for (const auto& cube : product_.guard(best_q, q2).cubes())
      for (std::size_t i = 0; i < world_.labeler.aps().size(); ++i)
        if ((cube.pos >> i & 1) && world_.ws.find_region(world_.labeler.aps()[i])) regions.push_back(i);
    const std::string* name = regions.empty() ? nullptr
        : &world_.labeler.aps()[regions[std::uniform_int_distribution<std::size_t>(0, regions.size() - 1)(rng_)]];
    // The node to grow: of least violation in best_q and, by a small tournament, nearest to
    // the region along free space (growing random nodes of a large tree creeps too slowly).
    const auto& nodes = tree_.frontier(best_q);
    std::uniform_int_distribution<std::size_t> pick(0, nodes.size() - 1);
    int v = nodes[pick(rng_)];
    if (name) {
      int best_d = world_.guide.distance(tree_.position(tree_.node(v).pos).x, *name);
      for (int k = 0; k < 8; ++k) {
        const int w = nodes[pick(rng_)];
        const int d = world_.guide.distance(tree_.position(tree_.node(w).pos).x, *name);
        if (d >= 0 && (best_d < 0 || d < best_d)) { v = w; best_d = d; }
      }
      if (least && best_d < 0) return biased(from, target, false);  // sealed off: pay violation elsewhere
    }
    from = tree_.position(tree_.node(v).pos).x;
    if (goal_point_ && target_dist_[static_cast<std::size_t>(q2)] == 0 && u01_(rng_) < 0.5) {
      target = *goal_point_;
      return true;
    }
    if (!name) {
      target = goal_point_ && target_dist_[static_cast<std::size_t>(q2)] == 0 ? *goal_point_ : uniform_point();
      return true;
    }
    // Toward the region along a shortest free route (TL-RRT*'s biased step); inside it when
    // the grid finds no route (a sealed goal: the relaxed product then pays the violation).
    if (auto p = world_.guide.toward(from, *name, 0.5 * step(), rng_)) {
      target = *p;
    } else {
      target = point_in(world_.ws.find_region(*name)->shape);
    }
    return true;
  }

  // The states with nodes and a positive distance to the target that no other such state
  // dominates in (least violation, distance), increasing. O(k log k) in the states with
  // nodes, and recomputed only when the tree's epoch changed (a state's first node or a
  // lower least violation): not a loop over all pairs of automaton states per sample.
  const std::vector<int>& pareto_states() {
    if (pareto_epoch_ == tree_.epoch() && pareto_valid_) return pareto_;
    pareto_valid_ = true;
    pareto_epoch_ = tree_.epoch();
    struct Key { int v, d, q; };
    std::vector<Key> keys;
    for (int q : tree_.occupied()) {
      const int d = target_dist_[static_cast<std::size_t>(q)];
      if (d > 0) keys.push_back({tree_.best_violation(q), d, q});
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.v != b.v ? a.v < b.v : a.d < b.d; });
    // q is dominated by a state of less violation and no larger distance, or of equal
    // violation and a smaller distance.
    pareto_.clear();
    int least_d_before = std::numeric_limits<int>::max();  // over the states of smaller violation
    for (std::size_t g = 0; g < keys.size();) {
      const int v = keys[g].v, group_d = keys[g].d;  // the group's least distance (sorted)
      std::size_t h = g;
      for (; h < keys.size() && keys[h].v == v; ++h)
        if (keys[h].d == group_d && keys[h].d < least_d_before) pareto_.push_back(keys[h].q);
      least_d_before = std::min(least_d_before, group_d);
      g = h;
    }
    std::sort(pareto_.begin(), pareto_.end());
    return pareto_;
  }

  // A product edge into a point: from node `node` (at near position `i` of connect) to
  // automaton state q2, with the violation known before the point's own crossings (connect:
  // D_V of leaving the near position; join: the whole segment's).
  struct EdgeIn { int q2; int i; int node; int violation; };

  // `edges` grouped by q2 (increasing), each group in its input order: a counting sort over
  // the states that occur, O(edges + groups log groups) and no allocation once the buffers
  // have grown (a stable_sort per new point, with its merge buffer, made iterations 1.7x
  // slower on 13-state automata: docs/benchmarks.md).
  const std::vector<EdgeIn>& group_by_target(const std::vector<EdgeIn>& edges) {
    if (group_start_.size() != static_cast<std::size_t>(product_.num_states()))
      group_start_.assign(static_cast<std::size_t>(product_.num_states()), 0);  // once per tree: O(|Q|)
    groups_.clear();
    for (const EdgeIn& e : edges)
      if (group_start_[static_cast<std::size_t>(e.q2)]++ == 0) groups_.push_back(e.q2);
    std::sort(groups_.begin(), groups_.end());
    int offset = 0;
    for (int q2 : groups_) {
      int& start = group_start_[static_cast<std::size_t>(q2)];
      const int count = start;
      start = offset;
      offset += count;
    }
    grouped_.resize(edges.size());
    for (const EdgeIn& e : edges) grouped_[static_cast<std::size_t>(group_start_[static_cast<std::size_t>(e.q2)]++)] = e;
    for (int q2 : groups_) group_start_[static_cast<std::size_t>(q2)] = 0;  // all zero again
    return grouped_;
  }

  Point uniform_point() {
    Point p = Point::Zero();
    for (int i = 0; i < world_.dim; ++i)
      p[i] = std::uniform_real_distribution<double>(world_.ws.bounds.min[i], world_.ws.bounds.max[i])(rng_);
    return p;
  }

  Point point_in(const geometry::Shape& shape) {
    const geometry::Aabb box = geometry::bounding_box(shape);
    for (int attempt = 0; attempt < 32; ++attempt) {
      Point p = Point::Zero();
      for (int i = 0; i < world_.dim; ++i) p[i] = std::uniform_real_distribution<double>(box.min[i], box.max[i])(rng_);
      if (geometry::contains(shape, p)) return p;
    }
    return geometry::centre(shape);
  }

  Point steer(const Point& from, const Point& to) const {
    const Point d = to - from;
    const double len = d.norm();
    return len <= step() ? to : Point(from + d * (step() / len));
  }

  // rewire: route near nodes through the new ones when that is cheaper. Visits the pairs
  // (near node in state q, new node u) joined by a transition u.q -> q, per near position
  // by increasing q, then in the order of `added`: the new nodes' transitions, sorted once,
  // merged with each near position's (q, node) list (no loop over all automaton states).
  template <class Ensure>
  void rewire(int pos, const std::vector<int>& added, const std::vector<int>& near, const std::vector<double>& length,
              Ensure&& ensure) {
    struct Pair { int q; std::size_t k; int first; };
    std::vector<Pair> pairs;
    for (std::size_t k = 0; k < added.size(); ++k) {
      const int uq = tree_.node(added[k]).q;
      for (int t = product_.first_transition(uq); t < product_.first_transition(uq + 1); ++t) {
        const int first = tree_.leave(pos, t);
        if (!product_.relax() && first > 0) continue;
        pairs.push_back({product_.target(t), k, first});
      }
    }
    std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.q != b.q ? a.q < b.q : a.k < b.k; });
    for (std::size_t i = 0; i < near.size(); ++i) {
      if (length[i] <= 1e-12) continue;
      const auto& at = tree_.nodes_at(near[i]);  // by increasing q; rewiring adds no node
      std::size_t j = 0;
      for (const Pair& pr : pairs) {
        while (j < at.size() && at[j].first < pr.q) ++j;
        if (j == at.size()) break;
        if (at[j].first != pr.q) continue;
        const int w = at[j].second;
        if (tree_.node(w).parent < 0) continue;
        const int u = added[pr.k];
        const Cost bound = tree_.node(u).cost + Cost{pr.first, length[i]};
        if (!objective_.less(bound, tree_.node(w).cost)) continue;
        // x_new -> near crosses the same labels as near -> x_new, read in q.
        const auto& seg = ensure(i);
        if (!seg.usable) break;
        const int mid = seg.inner(product_, pr.q);
        if (mid < 0 || (!product_.relax() && mid > 0)) continue;
        const Cost c = bound + Cost{mid, 0.0};
        if (objective_.less(c, tree_.node(w).cost)) tree_.reparent(w, u, c);
      }
    }
  }

 public:
  std::optional<Point> goal_point_;  // suffix trees: the root position to return to
  double goal_bias_ = 0.9;           // set from the options; lowered for refinement
  static constexpr double kLeastViolationShare = 0.75;  // of the biased samples (measured: docs/benchmarks.md)

 private:
  const World& world_;
  const RelaxedProduct& product_;
  const Objective& objective_;
  const spec::PlannerOptions& opt_;
  std::mt19937_64& rng_;
  std::vector<int> target_dist_;
  std::function<bool(int, int)> feasible_;  // transitions some point can enable
  Tree tree_;
  // Scratch buffers of connect and join (kept between iterations so that they allocate only to grow).
  std::vector<EdgeIn> edges_in_, grouped_;
  std::vector<int> group_start_, groups_;  // group_by_target's counters (all zero between calls)
  std::vector<int> pareto_;  // pareto_states(), valid for tree epoch pareto_epoch_
  std::uint64_t pareto_epoch_ = 0;
  bool pareto_valid_ = false;
  double gamma_ = 1.0;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
};

}  // namespace mvltl::planning::detail
