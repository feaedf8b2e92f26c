// Minimum-violation TL-RRT* (see tlrrt.hpp). One file, one concept per section:
// spatial index, trees, sampling, steering, choose-parent, rewire, suffix closing, extraction.
#include "mvltl/planning/tlrrt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/geometry/labels.hpp"
#include "mvltl/planning/decompose.hpp"
#include "mvltl/planning/guide.hpp"
#include "mvltl/planning/product.hpp"
#include "product_tree.hpp"

namespace mvltl::planning {

Termination Termination::after_seconds(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  return Termination([end] { return std::chrono::steady_clock::now() >= end; });
}

Termination Termination::operator||(const Termination& other) const {
  auto a = stop_;
  auto b = other.stop_;
  return Termination([a, b] { return a() || b(); });
}

namespace {

using geometry::Point;
using detail::Node;
using detail::Position;
using detail::SegmentInfo;
using detail::Tree;
using detail::World;

// A segment from a near position to the new point, checked on first use.
struct LazySegment {
  bool checked = false;
  bool usable = false;     // collision-free and of positive length
  SegmentInfo info;
  std::vector<int> inner;  // per q': violation of the labels crossed inside, read in q' (-1: invalid)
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
  std::vector<int> connect(const Point& x_new) {
    const std::size_t n = tree_.num_positions() + 1;
    const double radius = std::min(gamma_ * std::pow(std::log(static_cast<double>(n)) / static_cast<double>(n), 1.0 / world_.dim), step());
    // k-nearest RRT*: k = e (1 + 1/d) log n (Karaman & Frazzoli 2011), also within the radius.
    const auto k = static_cast<std::size_t>(std::ceil(M_E * (1.0 + 1.0 / world_.dim) * std::log(static_cast<double>(n)))) + 1;
    std::vector<int> near = tree_.near(x_new, std::max(radius, 1e-9), k);
    const int nearest = tree_.nearest(x_new);
    // A point already in the tree adds nothing (and exact duplicates would make the k-nearest
    // set, hence the plan, depend on the index's internal order).
    if ((tree_.position(nearest).x - x_new).norm() < 1e-9) return {};
    if (std::find(near.begin(), near.end(), nearest) == near.end() && (tree_.position(nearest).x - x_new).norm() <= step() + 1e-9)
      near.push_back(nearest);
    // Segments are checked lazily (collision and label trace are most of an iteration's
    // cost): candidates are visited in order of a lower bound of their cost (the labels
    // crossed inside a segment only add violation), and a segment is checked only when
    // its candidate could still win.
    const int nq = product_.num_states();
    std::vector<LazySegment> in(near.size());
    auto ensure = [&](std::size_t i) -> const LazySegment& {
      LazySegment& l = in[i];
      if (l.checked) return l;
      l.checked = true;
      l.info = world_.segment(tree_.position(near[i]).x, x_new);
      l.usable = l.info.free && l.info.length > 1e-12;
      if (!l.usable) return l;
      l.inner.assign(static_cast<std::size_t>(nq), 0);
      for (int q2 = 0; q2 < nq; ++q2) {
        int v = 0;
        for (std::size_t j = 1; j + 1 < l.info.labels.size() && v >= 0; ++j) {
          const int d = product_.violation(l.info.labels[j], q2, q2);
          v = d < 0 ? -1 : v + d;
        }
        l.inner[static_cast<std::size_t>(q2)] = v;
      }
      return l;
    };
    std::vector<double> length(near.size());
    for (std::size_t i = 0; i < near.size(); ++i) length[i] = (tree_.position(near[i]).x - x_new).norm();
    struct Candidate { Cost bound; std::size_t i; int node; int first; };
    std::vector<std::pair<int, std::pair<int, Cost>>> chosen;  // q -> (parent, cost)
    std::vector<Candidate> cands;
    for (int q2 = 0; q2 < nq; ++q2) {
      cands.clear();
      for (std::size_t i = 0; i < near.size(); ++i) {
        if (length[i] <= 1e-12) continue;
        const Position& from = tree_.position(near[i]);
        for (int q = 0; q < nq; ++q) {
          const int first = from.leave[static_cast<std::size_t>(q * nq + q2)];
          if (first < 0 || (!product_.relax() && first > 0)) continue;
          const int v = tree_.node_at(near[i], q);
          if (v < 0) continue;
          cands.push_back({tree_.node(v).cost + Cost{first, length[i]}, i, v, first});
        }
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
        const int mid = seg.inner[static_cast<std::size_t>(q2)];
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

 private:
  // Biased sampling (TL-RRT*): with probability goal_bias, grow from a node whose automaton
  // state is closest to the target toward a region its next transition's guard requires.
  bool sample(Point& from, Point& target) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    if (u01(rng_) < goal_bias_ && biased(from, target)) return true;
    target = uniform_point();
    from = tree_.position(tree_.nearest(target)).x;
    return true;
  }

  bool biased(Point& from, Point& target) {
    // The most promising automaton states: those not dominated in (least violation so far,
    // distance to the target); one of them at random. Least violation alone would keep
    // pushing at a sealed goal forever; distance alone would spread violation (in the relaxed
    // product every state is reached at once, by violating).
    std::vector<int> pareto;
    for (int q = 0; q < product_.num_states(); ++q) {
      const int d = target_dist_[static_cast<std::size_t>(q)];
      if (d <= 0 || tree_.nodes_in(q).empty()) continue;
      bool dominated = false;
      for (int r = 0; r < product_.num_states() && !dominated; ++r) {
        const int dr = target_dist_[static_cast<std::size_t>(r)];
        if (r == q || dr <= 0 || tree_.nodes_in(r).empty()) continue;
        const int v = tree_.best_violation(q), vr = tree_.best_violation(r);
        dominated = vr <= v && dr <= d && (vr < v || dr < d);
      }
      if (!dominated) pareto.push_back(q);
    }
    if (pareto.empty()) return false;
    const int best_q = pareto[std::uniform_int_distribution<std::size_t>(0, pareto.size() - 1)(rng_)];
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

  // rewire: route near nodes through the new ones when that is cheaper.
  template <class Ensure>
  void rewire(int pos, const std::vector<int>& added, const std::vector<int>& near, const std::vector<double>& length,
              Ensure&& ensure) {
    const int nq = product_.num_states();
    const Position& from = tree_.position(pos);
    for (std::size_t i = 0; i < near.size(); ++i) {
      if (length[i] <= 1e-12) continue;
      for (int q = 0; q < nq; ++q) {
        const int w = tree_.node_at(near[i], q);
        if (w < 0 || tree_.node(w).parent < 0) continue;
        for (int u : added) {
          const Node& un = tree_.node(u);
          const int first = from.leave[static_cast<std::size_t>(un.q * nq + q)];
          if (first < 0 || (!product_.relax() && first > 0)) continue;
          const Cost bound = un.cost + Cost{first, length[i]};
          if (!objective_.less(bound, tree_.node(w).cost)) continue;
          // x_new -> near crosses the same labels as near -> x_new, read in q.
          const auto& seg = ensure(i);
          if (!seg.usable) break;
          int mid = 0;
          for (std::size_t j = 1; j + 1 < seg.info.labels.size() && mid >= 0; ++j) {
            const int d = product_.violation(seg.info.labels[j], q, q);
            mid = d < 0 ? -1 : mid + d;
          }
          if (mid < 0 || (!product_.relax() && mid > 0)) continue;
          const Cost c = bound + Cost{mid, 0.0};
          if (objective_.less(c, tree_.node(w).cost)) tree_.reparent(w, u, c);
        }
      }
    }
  }

 public:
  std::optional<Point> goal_point_;  // suffix trees: the root position to return to
  double goal_bias_ = 0.9;           // set from the options; lowered for refinement

 private:
  const World& world_;
  const RelaxedProduct& product_;
  const Objective& objective_;
  const spec::PlannerOptions& opt_;
  std::mt19937_64& rng_;
  std::vector<int> target_dist_;
  std::function<bool(int, int)> feasible_;  // transitions some point can enable
  Tree tree_;
  double gamma_ = 1.0;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
};

// A suffix tree rooted at an accepting prefix node, and the best cycle found back to it.
struct SuffixSearch {
  int prefix_node;
  std::unique_ptr<Grower> grower;
  int root = 0;
  int best_node = -1;    // suffix node closing the cycle; -1 with `trivial`
  bool trivial = false;  // the root's self-loop is the cycle
  bool closed = false;
  Cost cycle;
};

// Can a robot centre satisfy some cube of q -> q' in this workspace? A cube is possible when
// no obstacle label must hold and the regions it requires pairwise overlap (bounding boxes:
// conservative). Steering toward transitions no point can enable is what makes the
// automaton-only distance useless (q0 -> accept on "l1 & l2 & l3 & l4" is one transition).
std::function<bool(int, int)> geometric_feasibility(const RelaxedProduct& product, const geometry::Workspace& ws) {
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
std::vector<int> guiding_distances(const RelaxedProduct& product, const std::vector<bool>& targets,
                                   const std::function<bool(int, int)>& feasible) {
  std::vector<int> d = product.distances_to(targets, feasible);
  const std::vector<int> plain = product.distances_to(targets);
  const int n = product.num_states();
  for (std::size_t q = 0; q < d.size(); ++q)
    if (d[q] < 0 && plain[q] >= 0) d[q] = plain[q] + n;
  return d;
}

void validate(const spec::PlannerOptions& o) {
  auto bad = [](const std::string& m) { throw std::invalid_argument("planner option " + m); };
  if (!o.step || !(*o.step > 0) || !std::isfinite(*o.step)) bad("step must be a positive number");
  if (o.iterations < 1) bad("iterations must be at least 1");
  if (o.beta && (!(*o.beta >= 0) || std::isnan(*o.beta))) bad("beta must be >= 0");
  if (!(o.goal_bias >= 0 && o.goal_bias <= 1)) bad("goal_bias must be in [0, 1]");
  if (!(o.rewire_factor > 0) || !std::isfinite(o.rewire_factor)) bad("rewire_factor must be positive");
  if (!(o.suffix_weight >= 0) || !std::isfinite(o.suffix_weight)) bad("suffix_weight must be >= 0");
  if (o.time_limit && !(*o.time_limit >= 0)) bad("time_limit must be >= 0");
}

}  // namespace

Plan plan_tlrrt(const spec::Spec& spec, const automata::Buchi& nba_in, const spec::PlannerOptions& options,
                const Termination& stop_in, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  validate(options);
  const automata::Buchi nba = automata::to_state_based(nba_in);
  const RelaxedProduct product(nba, options.relax);
  const Objective objective(options.beta);
  const World world(spec.workspace, nba.aps(), *options.step);
  if (!world.checker.point_free(spec.start))
    throw std::invalid_argument(spec.source + ": start: the start point is in collision or outside the bounds");
  Termination stop = options.time_limit ? (stop_in || Termination::after_seconds(*options.time_limit)) : stop_in;
  std::mt19937_64 rng(options.seed);

  Plan plan;
  plan.formula = nba_in.name();
  plan.aps = nba.aps();
  plan.automaton_hoa = automata::to_hoa(nba);

  const auto feasible = geometric_feasibility(product, spec.workspace);
  std::vector<bool> accepting_on_cycle(static_cast<std::size_t>(nba.num_states()), false);
  for (int q = 0; q < nba.num_states(); ++q)
    accepting_on_cycle[static_cast<std::size_t>(q)] = product.distance_to_acceptance()[static_cast<std::size_t>(q)] == 0;
  Grower prefix(world, product, objective, options, rng, guiding_distances(product, accepting_on_cycle, feasible), feasible);
  prefix.root(spec.start, nba.initial());
  std::vector<SuffixSearch> suffixes;
  constexpr std::size_t kMaxSuffixTrees = 2;
  std::int64_t it = 0, prefix_it = 0, suffix_it = 0;

  auto lasso_cost = [&](const SuffixSearch& s) {
    const Cost pre = prefix.tree().node(s.prefix_node).cost;
    return Cost{pre.violation + s.cycle.violation,
                pre.length + options.suffix_weight * s.cycle.length};
  };
  auto best_suffix = [&]() -> const SuffixSearch* {
    const SuffixSearch* best = nullptr;
    for (const auto& s : suffixes)
      if (s.closed && (!best || objective.less(lasso_cost(s), lasso_cost(*best)))) best = &s;
    return best;
  };
  auto note_solution = [&](const SuffixSearch& s) {
    if (!plan.stats.first_solution_s) {
      plan.stats.first_solution_s = elapsed();
      plan.stats.first_solution_iteration = it;
    }
    if (!plan.stats.first_feasible_s && lasso_cost(s).violation == 0) {
      plan.stats.first_feasible_s = elapsed();
      plan.stats.first_feasible_iteration = it;
    }
  };
  // Closing check of a suffix node back to the root (the edge is checked like every other).
  auto try_close = [&](SuffixSearch& s, int n) {
    Tree& t = s.grower->tree();
    const Node& nd = t.node(n);
    const Point& x = t.position(nd.pos).x;
    const Point& root_x = t.position(t.node(s.root).pos).x;
    if (n == s.root || (x - root_x).norm() > s.grower->step() + 1e-9) return;
    const int q_root = t.node(s.root).q;
    if (!product.has_transition(nd.q, q_root)) return;
    const SegmentInfo seg = world.segment(x, root_x);
    if (!seg.free || seg.length <= 1e-12) return;
    const auto viol = product.edge_violation(seg.labels, nd.q, q_root);
    if (!viol) return;
    const Cost c = nd.cost + Cost{*viol, seg.length};
    if (!s.closed || objective.less(c, s.cycle)) {
      s.closed = true;
      s.trivial = false;
      s.best_node = n;
      s.cycle = c;
      note_solution(s);
    }
  };
  auto start_suffix = [&](int prefix_node) {
    const Node& pn = prefix.tree().node(prefix_node);
    const Point x = prefix.tree().position(pn.pos).x;
    SuffixSearch s;
    s.prefix_node = prefix_node;
    std::vector<bool> target(static_cast<std::size_t>(nba.num_states()), false);
    target[static_cast<std::size_t>(pn.q)] = true;
    std::vector<int> dist = guiding_distances(product, target, feasible);
    // The root itself must leave and come back: distance 0 only after at least one move.
    s.grower = std::make_unique<Grower>(world, product, objective, options, rng, dist, feasible);
    s.grower->goal_point_ = x;
    s.root = s.grower->root(x, pn.q);
    // Trivial suffix: staying put, reading L(x) on a self-loop of the accepting state.
    const int v = product.violation(prefix.tree().position(pn.pos).label, pn.q, pn.q);
    if (v >= 0 && (options.relax || v == 0)) {
      s.closed = true;
      s.trivial = true;
      s.cycle = Cost{v, 0.0};
      note_solution(s);
    }
    suffixes.push_back(std::move(s));
  };

  // A new accepting prefix node becomes a suffix root while the pool has room; when full it
  // replaces the root of most violation (never the one holding the best lasso) if it has less.
  auto offer_root = [&](int n) {
    for (const auto& s : suffixes)
      if (s.prefix_node == n) return;
    if (suffixes.size() < kMaxSuffixTrees) {
      start_suffix(n);
      return;
    }
    const SuffixSearch* keep = best_suffix();
    std::size_t worst = suffixes.size();
    for (std::size_t k = 0; k < suffixes.size(); ++k) {
      if (&suffixes[k] == keep) continue;
      if (worst == suffixes.size() || objective.less(prefix.tree().node(suffixes[worst].prefix_node).cost,
                                                    prefix.tree().node(suffixes[k].prefix_node).cost))
        worst = k;
    }
    if (worst < suffixes.size() &&
        prefix.tree().node(n).cost.violation < prefix.tree().node(suffixes[worst].prefix_node).cost.violation) {
      suffixes.erase(suffixes.begin() + static_cast<long>(worst));
      start_suffix(n);
    }
  };
  const std::int64_t budget = options.iterations;
  std::vector<bool> used_as_root;
  // Phase 1 (TL-RRT*): the prefix tree alone, `iterations` times. Accepting nodes get a
  // provisional root (its stay-put cycle, if any, is a first plan), not yet a suffix tree.
  const double phase1_time = options.time_limit ? *options.time_limit / 3.0 : std::numeric_limits<double>::infinity();
  auto check_feasible = [&] {
    if (!plan.stats.first_feasible_s && !suffixes.empty())  // prefix rewiring can make a lasso feasible
      if (const SuffixSearch* b = best_suffix(); b && lasso_cost(*b).violation == 0) note_solution(*b);
  };
  for (; prefix_it < budget && !stop() && elapsed() < phase1_time; ++prefix_it, ++it) {
    for (int n : prefix.iterate())
      if (product.accepting(prefix.tree().node(n).q)) offer_root(n);
    if (prefix_it % 32 == 0)  // rewiring lowers the cost of existing accepting nodes
      for (int q = 0; q < nba.num_states(); ++q)
        if (product.accepting(q) && !prefix.tree().nodes_in(q).empty()) {
          int best_node = -1;
          for (int m : prefix.tree().frontier(q))
            if (best_node < 0 || objective.less(prefix.tree().node(m).cost, prefix.tree().node(best_node).cost)) best_node = m;
          if (best_node >= 0) offer_root(best_node);
        }
    check_feasible();
    if (progress && it % 256 == 0) progress(it, 3 * budget, best_suffix() != nullptr);
  }
  // Phase 2: suffix trees from the best accepting prefix nodes (fresh, so that each gets the
  // full budget from a root of least violation), `iterations` each, round robin.
  {
    std::vector<int> roots;
    for (int q = 0; q < nba.num_states(); ++q)
      if (product.accepting(q))
        for (int m : prefix.tree().nodes_in(q)) roots.push_back(m);
    std::sort(roots.begin(), roots.end(), [&](int a, int b) { return objective.less(prefix.tree().node(a).cost, prefix.tree().node(b).cost); });
    const SuffixSearch* best_now = best_suffix();
    std::vector<SuffixSearch> kept;
    if (best_now) {  // keep the provisional lasso in case the suffix trees find nothing better
      for (auto& sf : suffixes)
        if (&sf == best_now) kept.push_back(std::move(sf));
    }
    suffixes = std::move(kept);
    for (std::size_t k = 0; k < roots.size() && suffixes.size() < kMaxSuffixTrees; ++k) {
      bool dup = false;
      for (const auto& sf : suffixes) dup = dup || sf.prefix_node == roots[k];
      if (!dup) start_suffix(roots[k]);
    }
  }
  // From here on the prefix tree only refines (uniform samples shorten paths best; the
  // biased ones served to find the accepting states). It gets one iteration per round.
  prefix.goal_bias_ = std::min(options.goal_bias, 0.1);
  std::vector<std::int64_t> grown(suffixes.size(), 0);
  for (bool any = true; any && !stop();) {
    any = false;
    if (prefix_it < budget) {
      prefix.iterate();
      ++prefix_it;
      ++it;
    }
    for (std::size_t k = 0; k < suffixes.size() && !stop(); ++k) {
      SuffixSearch& sf = suffixes[k];
      if (grown[k] >= budget || (sf.trivial && sf.cycle.violation == 0)) continue;
      any = true;
      ++grown[k];
      ++suffix_it;
      ++it;
      for (int n : sf.grower->iterate()) try_close(sf, n);
      check_feasible();
      if (progress && it % 256 == 0) progress(it, 3 * budget, best_suffix() != nullptr);
    }
  }
  // Phase 3 (anytime): time left under a time limit goes to the prefix tree (rewiring shortens
  // the roots' prefixes; stay-put cycles of new accepting nodes are considered below).
  if (options.time_limit)
    for (; prefix_it < budget && !stop(); ++prefix_it, ++it) {
      prefix.iterate();
      if (progress && it % 256 == 0) progress(it, 3 * budget, best_suffix() != nullptr);
    }
  // Any accepting prefix node whose stay-put cycle beats the best lasso becomes the answer
  // (co-safe tasks: the best accepting node of the prefix tree, whenever it was found).
  {
    int best_trivial = -1;
    Cost best_cost;
    for (int q = 0; q < nba.num_states(); ++q) {
      if (!product.accepting(q)) continue;
      for (int n : prefix.tree().nodes_in(q)) {
        const int v = product.violation(prefix.tree().position(prefix.tree().node(n).pos).label, q, q);
        if (v < 0 || (!options.relax && v > 0)) continue;
        const Cost c = prefix.tree().node(n).cost + Cost{v, 0.0};
        if (best_trivial < 0 || objective.less(c, best_cost)) { best_trivial = n; best_cost = c; }
      }
    }
    const SuffixSearch* current = best_suffix();
    if (best_trivial >= 0 && (!current || objective.less(best_cost, lasso_cost(*current)))) {
      bool present = false;
      for (const auto& sf : suffixes) present = present || sf.prefix_node == best_trivial;
      if (!present) start_suffix(best_trivial);
    }
  }
  plan.stats.iterations = it;
  plan.stats.prefix_iterations = prefix_it;
  plan.stats.suffix_iterations = suffix_it;
  plan.stats.nodes = prefix.tree().num_nodes();
  for (const auto& s : suffixes) plan.stats.nodes += s.grower->tree().num_nodes();

  const SuffixSearch* best = best_suffix();
  if (best) {
    plan.found = true;
    auto to_node = [&](const Tree& t, int n) {
      const Node& nd = t.node(n);
      return PathNode{t.position(nd.pos).x, nd.q, t.position(nd.pos).label};
    };
    for (int n : prefix.tree().path_to(best->prefix_node)) plan.prefix.push_back(to_node(prefix.tree(), n));
    const Tree& st = best->grower->tree();
    if (best->trivial) {
      plan.suffix.push_back(to_node(st, best->root));
    } else {
      for (int n : st.path_to(best->best_node)) plan.suffix.push_back(to_node(st, n));
      plan.suffix.push_back(to_node(st, best->root));
    }
    // Costs and violation steps, recomputed along the extracted path.
    auto account = [&](const std::vector<PathNode>& path, const std::string& part, int& violation, double& length) {
      violation = 0;
      length = 0;
      if (path.size() == 1 && part == "suffix") {  // trivial cycle: one self-loop read
        const int v = product.violation(path[0].label, path[0].q, path[0].q);
        if (v > 0) plan.violation_steps.push_back({part, 0, path[0].q, path[0].q, product.guard(path[0].q, path[0].q).to_string(plan.aps), path[0].label, v});
        violation = std::max(v, 0);
        return;
      }
      for (std::size_t i = 0; i + 1 < path.size(); ++i) {
        const SegmentInfo seg = world.segment(path[i].x, path[i + 1].x);
        length += seg.length;
        const int q = path[i].q, q2 = path[i + 1].q;
        const int first = product.violation(seg.labels.front(), q, q2);
        if (first > 0) plan.violation_steps.push_back({part, static_cast<int>(i), q, q2, product.guard(q, q2).to_string(plan.aps), seg.labels.front(), first});
        violation += std::max(first, 0);
        for (std::size_t j = 1; j + 1 < seg.labels.size(); ++j) {
          const int d = product.violation(seg.labels[j], q2, q2);
          if (d > 0) plan.violation_steps.push_back({part, static_cast<int>(i), q2, q2, product.guard(q2, q2).to_string(plan.aps), seg.labels[j], d});
          violation += std::max(d, 0);
        }
      }
    };
    account(plan.prefix, "prefix", plan.violation_prefix, plan.prefix_length);
    account(plan.suffix, "suffix", plan.violation_suffix, plan.suffix_length);
    plan.feasible = plan.violation_total() == 0;
    plan.objective = objective.scalar(Cost{plan.violation_total(), plan.prefix_length + options.suffix_weight * plan.suffix_length});
    decompose(plan, nba);
  }
  plan.stats.time_s = elapsed();
  if (progress) progress(it, it, plan.found);
  return plan;
}

Plan plan_spec(const spec::Spec& spec, const Termination& stop, const Progress& progress) {
  const automata::Buchi nba = automata::translate(spec.task);
  spec::check_task_aps(spec, nba.aps());
  return plan_tlrrt(spec, nba, spec.planner, stop, progress);
}

}  // namespace mvltl::planning
