// Minimum-violation TL-RRT* (see tlrrt.hpp): one planner object whose named steps run in
// order: bound (the violation certificate), grow the prefix tree, seed the suffix trees, grow
// them, find and seed the witness while above the bound (in a large world as soon as the prefix
// tree stalls), grow on while above the bound, refine, extract the lasso and account for it.
// The trees are in product_tree.hpp, their growth in grower.hpp.
#include "mvltl/planning/tlrrt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/planning/certificate.hpp"
#include "mvltl/planning/decompose.hpp"
#include "mvltl/planning/free_space.hpp"
#include "mvltl/planning/product.hpp"
#include "grower.hpp"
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
using detail::Grower;
using detail::Node;
using detail::SegmentInfo;
using detail::Tree;
using detail::World;

// A suffix tree rooted at an accepting prefix node, and the best cycle found back to it.
struct SuffixSearch {
  int prefix_node;
  std::unique_ptr<Grower> grower;
  int root = 0;
  int best_node = -1;    // suffix node closing the cycle; -1 with `trivial`
  bool trivial = false;  // the root's self-loop is the cycle
  bool closed = false;
  Cost cycle;
  std::int64_t grown = 0;  // iterations done
};

void validate(const spec::PlannerOptions& o) {
  auto bad = [](const std::string& m) { throw std::invalid_argument("planner option " + m); };
  if (!o.step || !(*o.step > 0) || !std::isfinite(*o.step)) bad("step must be a positive number");
  if (o.iterations < 1) bad("iterations must be at least 1");
  if (o.beta && (!(*o.beta >= 0) || std::isnan(*o.beta))) bad("beta must be >= 0");
  if (!(o.goal_bias >= 0 && o.goal_bias <= 1)) bad("goal_bias must be in [0, 1]");
  if (!(o.rewire_factor > 0) || !std::isfinite(o.rewire_factor)) bad("rewire_factor must be positive");
  if (!(o.suffix_weight >= 0) || !std::isfinite(o.suffix_weight)) bad("suffix_weight must be >= 0");
  if (o.time_limit && !(*o.time_limit >= 0)) bad("time_limit must be >= 0");
  if (o.bound_resolution && (!(*o.bound_resolution > 0) || !std::isfinite(*o.bound_resolution)))
    bad("bound_resolution must be a positive number");
  if (o.bound_iterations && *o.bound_iterations < 0) bad("bound_iterations must be >= 0");
  if (o.suffix_trees < 1) bad("suffix_trees must be at least 1");
  if (!(o.prefix_time_share >= 0 && o.prefix_time_share <= 1)) bad("prefix_time_share must be in [0, 1]");
  if (!(o.refine_goal_bias >= 0 && o.refine_goal_bias <= 1)) bad("refine_goal_bias must be in [0, 1]");
}

// PlannerOptions::max_automaton_states, checked on the automaton as given and on its
// state-based form (which may have up to twice the states) before anything is built for it.
void check_size(const automata::Buchi& nba, const spec::PlannerOptions& o, const char* which) {
  if (o.max_automaton_states <= 0 || nba.num_states() <= o.max_automaton_states) return;
  throw PlannerLimit("max_automaton_states", nba.num_states(), o.max_automaton_states,
                     std::string("the ") + which + " has " + std::to_string(nba.num_states()) +
                         " states, more than the planner option max_automaton_states = " +
                         std::to_string(o.max_automaton_states) +
                         " (a smaller automaton or formula, or a larger max_automaton_states in the spec's planner: "
                         "section; 0: no limit)");
}

automata::Buchi state_based_within_budget(const automata::Buchi& nba, const spec::PlannerOptions& o) {
  check_size(nba, o, "automaton");
  automata::Buchi sb = automata::to_state_based(nba);
  check_size(sb, o, "state-based automaton");
  return sb;
}

class TlRrtPlanner {
 public:
  TlRrtPlanner(const spec::Spec& spec, const automata::Buchi& nba_in, const spec::PlannerOptions& options,
               const geometry::CollisionChecker& checker, const Termination& stop, const Progress& progress)
      : t0_(std::chrono::steady_clock::now()), spec_(spec), options_(options),
        nba_(state_based_within_budget(nba_in, options)), product_(nba_, options.relax), objective_(options.beta),
        world_(spec.workspace, checker, nba_.aps(), *options.step),
        // (the limit counts from the planner's start: setting up a large world spends it too)
        stop_(options.time_limit ? (stop || Termination::after_seconds(*options.time_limit - elapsed())) : stop),
        progress_(progress), rng_(options.seed), feasible_(detail::geometric_feasibility(product_, spec.workspace)) {
    if (!checker.point_free(spec.start))
      throw std::invalid_argument(spec.source + ": start: the start point is in collision or outside the bounds");
    plan_.formula = nba_in.name();
    plan_.aps = nba_.aps();
    plan_.automaton_hoa = automata::to_hoa(nba_);
    std::vector<bool> accepting_on_cycle(static_cast<std::size_t>(nba_.num_states()), false);
    for (int q = 0; q < nba_.num_states(); ++q)
      accepting_on_cycle[static_cast<std::size_t>(q)] = product_.distance_to_acceptance()[static_cast<std::size_t>(q)] == 0;
    prefix_ = std::make_unique<Grower>(world_, product_, objective_, options_, rng_,
                                       detail::guiding_distances(product_, accepting_on_cycle, feasible_), feasible_);
    prefix_->root(spec.start, nba_.initial());
  }

  Plan solve() {
    bound();
    const Certificate& c = plan_.certificate;
    if (c.computed && !c.lower_bound) return finish();  // proven: no plan exists
    prefix_until_ = options_.time_limit ? options_.prefix_time_share * *options_.time_limit
                                        : std::numeric_limits<double>::infinity();
    grow_prefix();
    seed_suffixes();
    grow_suffixes();
    if (above_bound()) {
      if (!witness_tried_) {
        find_witness(stop_);
        seed_witness();
      }
      grow_to_bound();
    }
    space_.reset();
    refine();
    adopt_stay_put();
    extract_lasso();
    return finish();
  }

 private:
  // share of the time limit the lower bound's decomposition may take (the trees get the rest)
  static constexpr double kBoundTimeShare = 0.5;
  // A bound's decomposition of more cells than this is a large world (witness_when_stalled).
  static constexpr std::size_t kLargeWorldCells = 100000;
  // Prefix iterations without a better plan that count as a stall there.
  static constexpr std::int64_t kStallIterations = 1000;
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  Tree& prefix_tree() { return prefix_->tree(); }
  std::int64_t budget() const { return options_.iterations; }
  void report() {
    if (progress_ && it_ % 256 == 0) progress_(it_, (1 + options_.suffix_trees) * budget(), best_suffix() != nullptr);
  }

  // ---- bound: the violation lower bound of the certificate, before any tree.
  void bound() {
    if (!options_.certify) return;
    const double t = elapsed();
    // Its share of the time limit (the trees need the rest): a world whose decomposition takes
    // longer gets no certificate, not a plan past its time limit (computed: false, stopped).
    const Termination stop = options_.time_limit
                                 ? stop_ || Termination::after_seconds(kBoundTimeShare * *options_.time_limit - t)
                                 : stop_;
    Certificate& c = plan_.certificate;
    try {
      space_.emplace(spec_.workspace, nba_.aps(), decomposition(false, stop));
      bound_ = violation_lower_bound(*space_, product_, world_.labeler, spec_.start);
      c.computed = bound_.computed;
      c.lower_bound = bound_.violation;
      c.resolution = space_->resolution();
      c.cells = space_->cells().size();
      c.zones = bound_.zones;
    } catch (const DecompositionStopped&) {
      space_.reset();
      bound_ = ViolationBound{};
      c.stopped = true;
    }
    c.bound_time_s = c.time_s = elapsed() - t;
  }

  FreeSpaceOptions decomposition(bool resolve_passages, const Termination& stop) const {
    FreeSpaceOptions fo;
    fo.resolution = options_.bound_resolution.value_or(0.0);
    fo.resolve_passages = resolve_passages;
    // (progress_ too, so that the front ends see Ctrl-C while a large world is decomposed)
    fo.stop = [this, stop] {
      if (progress_) progress_(it_, (1 + options_.suffix_trees) * budget(), false);
      return stop();
    };
    return fo;
  }

  // ---- witness_when_stalled: in a large world (a bound's decomposition of more than
  // kLargeWorldCells cells) a prefix tree that has not improved its best plan for
  // kStallIterations while above the bound seldom meets it within its share of the time, and the
  // witness costs about what the bound did: the witness then comes at once instead of after the
  // prefix phase. The two swap places, each keeping its time of the trees-first order (under a
  // time limit the witness may run until the prefix phase's remaining time is all that is left,
  // and the prefix tree then gets that time), so a plan at the bound comes up to a prefix phase
  // sooner (random 2D boxes, 3 000 and 30 000, a 4 000-cell grid map); a tree that meets the
  // bound at once is not held up (300 boxes in 3D: 180 iterations). The examples'
  // decompositions are far smaller: their plans are those of the trees-first order.
  void witness_when_stalled() {
    if (prefix_it_ % 32 != 0 || witness_tried_ || !space_ || plan_.certificate.cells <= kLargeWorldCells) return;
    const SuffixSearch* best = best_suffix();
    const int violation = best ? lasso_cost(*best).violation : std::numeric_limits<int>::max();
    if (violation < best_violation_) best_violation_ = violation, improved_at_ = prefix_it_;
    if (prefix_it_ - improved_at_ >= kStallIterations && above_bound()) witness_before_trees();
  }

  void witness_before_trees() {
    if (!options_.time_limit) {
      find_witness(stop_);
      seed_witness();
      return;
    }
    const double prefix_time = std::max(prefix_until_ - elapsed(), 0.0);
    find_witness(stop_ || Termination::after_seconds(*options_.time_limit - prefix_time - elapsed()));
    seed_witness();
    prefix_until_ = elapsed() + prefix_time;
  }

  // ---- find_witness: when the trees stay above the bound (or first, see witness_first), the
  // free-cell roadmap's lasso (the bound's decomposition refined: free cells along every passage).
  void find_witness(const Termination& stop) {
    const double t = elapsed();
    Certificate& c = plan_.certificate;
    witness_tried_ = true;
    try {
      const FreeSpaceOptions fo = decomposition(true, stop);
      const std::size_t coarse_cells = space_ ? space_->cells().size() : 0;
      if (space_) space_->refine_passages(fo.stop);
      else space_.emplace(spec_.workspace, nba_.aps(), fo);
      const FreeSpace& space = *space_;
      // (no passage split a cell: the bound of the same cells is the one computed)
      ViolationBound fine;
      if (space.cells().size() != coarse_cells)
        fine = violation_lower_bound(space, product_, world_.labeler, spec_.start);
      witness_ = witness_lasso(space, product_, world_.labeler, world_.checker, spec_.start, *options_.step,
                               objective_, options_.suffix_weight, fine.computed ? fine : bound_,
                               [&stop] { return stop(); });
      if (witness_.found()) c.witness = witness_.cost.violation;
      c.witness_cells = space.cells().size();
    } catch (const DecompositionStopped&) {   // the time limit (or Ctrl-C): no witness
      c.stopped = true;
    }
    space_.reset();  // (its memory goes back before the trees grow on)
    c.time_s += elapsed() - t;
  }

  bool above_bound() const {
    const SuffixSearch* best = best_suffix();
    const auto& lb = plan_.certificate.lower_bound;
    return lb && (!best || lasso_cost(*best).violation > *lb);
  }

  // ---- seed_witness: the witness path into the prefix tree, its cycle into a suffix tree
  // (rooted at the prefix tree's node where the witness path ends).
  void seed_witness() {
    if (!witness_.found()) return;
    std::vector<Point> points;
    for (std::size_t i = 1; i < witness_.prefix.size(); ++i) points.push_back(witness_.prefix[i].x);
    const int last = prefix_->add_chain(0, points);
    if (last < 0) return;
    const int node = prefix_tree().node_at(last, witness_.prefix.back().q);
    if (node < 0) return;
    for (const auto& sf : suffixes_)
      if (sf.prefix_node == node) return;
    start_suffix(node);  // beside the pool's trees: it holds the witness cycle
    SuffixSearch& s = suffixes_.back();
    if (witness_.suffix.size() < 2) return;  // a stay-put cycle: start_suffix found it
    std::vector<Point> cycle;
    for (std::size_t i = 1; i + 1 < witness_.suffix.size(); ++i) cycle.push_back(witness_.suffix[i].x);
    const int end = cycle.empty() ? s.root : s.grower->add_chain(s.grower->tree().node(s.root).pos, cycle);
    if (end < 0) return;
    for (const auto& [q, n] : s.grower->tree().nodes_at(end)) try_close(s, n);
  }

  // ---- grow_prefix (TL-RRT* phase 1): the prefix tree alone, `iterations` times. Accepting
  // nodes get a provisional suffix search (its stay-put cycle, if any, is a first plan).
  void grow_prefix() {
    for (; prefix_it_ < budget() && !stop_() && elapsed() < prefix_until_; ++prefix_it_, ++it_) {
      prefix_step();
      if (prefix_it_ % 32 == 0) offer_best_accepting();  // rewiring lowers their costs
      witness_when_stalled();
      report();
    }
  }

  void prefix_step() {
    for (int n : prefix_->iterate())
      if (product_.accepting(prefix_tree().node(n).q)) offer_root(n);
    check_feasible();
  }

  void offer_best_accepting() {
    for (int q : prefix_tree().occupied()) {  // the states with nodes, increasing
      if (!product_.accepting(q)) continue;
      int best_node = -1;
      for (int m : prefix_tree().frontier(q))
        if (best_node < 0 || objective_.less(prefix_tree().node(m).cost, prefix_tree().node(best_node).cost)) best_node = m;
      if (best_node >= 0) offer_root(best_node);
    }
  }

  // ---- seed_suffixes (phase 2): fresh suffix trees from the best accepting prefix nodes, so
  // that each gets the full budget from a root of least violation; the best lasso so far stays.
  void seed_suffixes() {
    std::vector<int> roots;
    for (int q : prefix_tree().occupied())
      if (product_.accepting(q))
        for (int m : prefix_tree().nodes_in(q)) roots.push_back(m);
    std::sort(roots.begin(), roots.end(), [&](int a, int b) {
      return objective_.less(prefix_tree().node(a).cost, prefix_tree().node(b).cost);
    });
    std::vector<SuffixSearch> kept;
    if (const SuffixSearch* best_now = best_suffix())
      for (auto& sf : suffixes_)
        if (&sf == best_now) kept.push_back(std::move(sf));
    suffixes_ = std::move(kept);
    for (std::size_t k = 0; k < roots.size() && suffixes_.size() < static_cast<std::size_t>(options_.suffix_trees); ++k) {
      bool dup = false;
      for (const auto& sf : suffixes_) dup = dup || sf.prefix_node == roots[k];
      if (!dup) start_suffix(roots[k]);
    }
  }

  // ---- grow_suffixes: round robin, `iterations` each; the prefix tree gets one iteration per
  // round while it has budget left, at refine_goal_bias (it only shortens paths now).
  void grow_suffixes() {
    prefix_->goal_bias_ = std::min(options_.goal_bias, options_.refine_goal_bias);
    round_robin(budget(), false);
  }

  // ---- grow_to_bound: while the best plan is above the certificate's lower bound, both
  // phases go on (biased again, new accepting prefix nodes offered as roots).
  void grow_to_bound() {
    if (!above_bound()) return;
    prefix_->goal_bias_ = options_.goal_bias;
    const std::int64_t extra = options_.bound_iterations.value_or(options_.iterations);
    round_robin(budget() + extra, true);
    prefix_->goal_bias_ = std::min(options_.goal_bias, options_.refine_goal_bias);
  }

  void round_robin(std::int64_t per_tree, bool until_bound) {
    const std::int64_t prefix_limit = until_bound ? per_tree : budget();
    for (bool any = true; any && !stop_() && (!until_bound || above_bound());) {
      any = false;
      if (prefix_it_ < prefix_limit) {
        if (until_bound) {
          prefix_step();
          if (prefix_it_ % 32 == 0) offer_best_accepting();
          any = true;
        } else {
          prefix_->iterate();
        }
        ++prefix_it_;
        ++it_;
      }
      for (std::size_t k = 0; k < suffixes_.size() && !stop_(); ++k) {
        SuffixSearch& sf = suffixes_[k];
        if (sf.grown >= per_tree || (sf.trivial && sf.cycle.violation == 0)) continue;
        any = true;
        ++sf.grown;
        ++suffix_it_;
        ++it_;
        for (int n : sf.grower->iterate()) try_close(sf, n);
        check_feasible();
        report();
      }
    }
  }

  // ---- refine (anytime): time left under a time limit goes to the prefix tree (rewiring
  // shortens the roots' prefixes; stay-put cycles of new accepting nodes count below).
  void refine() {
    if (!options_.time_limit) return;
    for (; prefix_it_ < budget() && !stop_(); ++prefix_it_, ++it_) {
      prefix_->iterate();
      report();
    }
  }

  // Any accepting prefix node whose stay-put cycle beats the best lasso becomes the answer
  // (co-safe tasks: the best accepting node of the prefix tree, whenever it was found).
  void adopt_stay_put() {
    int best_trivial = -1;
    Cost best_cost;
    for (int q : prefix_tree().occupied()) {
      if (!product_.accepting(q)) continue;
      for (int n : prefix_tree().nodes_in(q)) {
        const int v = product_.violation(prefix_tree().position(prefix_tree().node(n).pos).label, q, q);
        if (v < 0 || (!options_.relax && v > 0)) continue;
        const Cost c = prefix_tree().node(n).cost + Cost{v, 0.0};
        if (best_trivial < 0 || objective_.less(c, best_cost)) { best_trivial = n; best_cost = c; }
      }
    }
    const SuffixSearch* current = best_suffix();
    if (best_trivial >= 0 && (!current || objective_.less(best_cost, lasso_cost(*current)))) {
      bool present = false;
      for (const auto& sf : suffixes_) present = present || sf.prefix_node == best_trivial;
      if (!present) start_suffix(best_trivial);
    }
  }

  // ---- extract_lasso: the best lasso of the trees, or the witness when that is better.
  void extract_lasso() {
    const SuffixSearch* best = best_suffix();
    const bool use_witness = witness_.found() && (!best || objective_.less(witness_.cost, lasso_cost(*best)));
    if (!best && !use_witness) return;
    plan_.found = true;
    if (use_witness) {
      plan_.prefix = witness_.prefix;
      plan_.suffix = witness_.suffix;
    } else {
      auto to_node = [](const Tree& t, int n) {
        const Node& nd = t.node(n);
        return PathNode{t.position(nd.pos).x, nd.q, t.position(nd.pos).label};
      };
      for (int n : prefix_tree().path_to(best->prefix_node)) plan_.prefix.push_back(to_node(prefix_tree(), n));
      const Tree& st = best->grower->tree();
      if (best->trivial) {
        plan_.suffix.push_back(to_node(st, best->root));
      } else {
        for (int n : st.path_to(best->best_node)) plan_.suffix.push_back(to_node(st, n));
        plan_.suffix.push_back(to_node(st, best->root));
      }
    }
    account(plan_.prefix, "prefix", plan_.violation_prefix, plan_.prefix_length);
    account(plan_.suffix, "suffix", plan_.violation_suffix, plan_.suffix_length);
    plan_.feasible = plan_.violation_total() == 0;
    plan_.objective = objective_.scalar(
        Cost{plan_.violation_total(), plan_.prefix_length + options_.suffix_weight * plan_.suffix_length});
    decompose(plan_, nba_);
  }

  // ---- account: violation and length recomputed along the extracted path (exact traces).
  void account(const std::vector<PathNode>& path, const std::string& part, int& violation, double& length) {
    violation = 0;
    length = 0;
    auto step = [&](int edge, int q, int q2, std::uint64_t label) {
      const int v = product_.violation(label, q, q2);
      if (v > 0) plan_.violation_steps.push_back({part, edge, q, q2, product_.guard(q, q2).to_string(plan_.aps), label, v});
      violation += std::max(v, 0);
    };
    if (path.size() == 1 && part == "suffix") {  // trivial cycle: one self-loop read
      step(0, path[0].q, path[0].q, path[0].label);
      return;
    }
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const SegmentInfo seg = world_.segment(path[i].x, path[i + 1].x);
      length += seg.length;
      const int q = path[i].q, q2 = path[i + 1].q;
      step(static_cast<int>(i), q, q2, seg.labels.front());
      for (std::size_t j = 1; j + 1 < seg.labels.size(); ++j) step(static_cast<int>(i), q2, q2, seg.labels[j]);
    }
  }

  Plan finish() {
    plan_.stats.iterations = it_;
    plan_.stats.prefix_iterations = prefix_it_;
    plan_.stats.suffix_iterations = suffix_it_;
    plan_.stats.nodes = prefix_tree().num_nodes();
    for (const auto& s : suffixes_) plan_.stats.nodes += s.grower->tree().num_nodes();
    plan_.stats.time_s = elapsed();
    if (progress_) progress_(it_, it_, plan_.found);
    return std::move(plan_);
  }

  // ---- the pool of suffix searches.
  Cost lasso_cost(const SuffixSearch& s) const {
    const Cost pre = prefix_->tree().node(s.prefix_node).cost;
    return Cost{pre.violation + s.cycle.violation, pre.length + options_.suffix_weight * s.cycle.length};
  }

  const SuffixSearch* best_suffix() const {
    const SuffixSearch* best = nullptr;
    for (const auto& s : suffixes_)
      if (s.closed && (!best || objective_.less(lasso_cost(s), lasso_cost(*best)))) best = &s;
    return best;
  }

  void note_solution(const SuffixSearch& s) {
    if (!plan_.stats.first_solution_s) {
      plan_.stats.first_solution_s = elapsed();
      plan_.stats.first_solution_iteration = it_;
    }
    if (!plan_.stats.first_feasible_s && lasso_cost(s).violation == 0) {
      plan_.stats.first_feasible_s = elapsed();
      plan_.stats.first_feasible_iteration = it_;
    }
  }

  void check_feasible() {  // prefix rewiring can make a lasso feasible
    if (!plan_.stats.first_feasible_s && !suffixes_.empty())
      if (const SuffixSearch* b = best_suffix(); b && lasso_cost(*b).violation == 0) note_solution(*b);
  }

  // Closing check of a suffix node back to the root (the edge is checked like every other).
  void try_close(SuffixSearch& s, int n) {
    Tree& t = s.grower->tree();
    const Node& nd = t.node(n);
    const Point& x = t.position(nd.pos).x;
    const Point& root_x = t.position(t.node(s.root).pos).x;
    if (n == s.root || (x - root_x).norm() > s.grower->step() + 1e-9) return;
    const int q_root = t.node(s.root).q;
    if (!product_.has_transition(nd.q, q_root)) return;
    const SegmentInfo seg = world_.segment(x, root_x);
    if (!seg.free || seg.length <= 1e-12) return;
    const auto viol = product_.edge_violation(seg.labels, nd.q, q_root);
    if (!viol) return;
    const Cost c = nd.cost + Cost{*viol, seg.length};
    if (!s.closed || objective_.less(c, s.cycle)) {
      s.closed = true;
      s.trivial = false;
      s.best_node = n;
      s.cycle = c;
      note_solution(s);
    }
  }

  void start_suffix(int prefix_node) {
    const Node& pn = prefix_tree().node(prefix_node);
    const Point x = prefix_tree().position(pn.pos).x;
    SuffixSearch s;
    s.prefix_node = prefix_node;
    std::vector<bool> target(static_cast<std::size_t>(nba_.num_states()), false);
    target[static_cast<std::size_t>(pn.q)] = true;
    // The root itself must leave and come back: distance 0 only after at least one move.
    s.grower = std::make_unique<Grower>(world_, product_, objective_, options_, rng_,
                                        detail::guiding_distances(product_, target, feasible_), feasible_);
    s.grower->goal_point_ = x;
    s.root = s.grower->root(x, pn.q);
    // Trivial suffix: staying put, reading L(x) on a self-loop of the accepting state.
    const int v = product_.violation(prefix_tree().position(pn.pos).label, pn.q, pn.q);
    if (v >= 0 && (options_.relax || v == 0)) {
      s.closed = true;
      s.trivial = true;
      s.cycle = Cost{v, 0.0};
      note_solution(s);
    }
    suffixes_.push_back(std::move(s));
  }

  // A new accepting prefix node becomes a suffix root while the pool has room; when full it
  // replaces the root of most violation (never the one holding the best lasso) if it has less.
  void offer_root(int n) {
    for (const auto& s : suffixes_)
      if (s.prefix_node == n) return;
    if (suffixes_.size() < static_cast<std::size_t>(options_.suffix_trees)) {
      start_suffix(n);
      return;
    }
    const SuffixSearch* keep = best_suffix();
    std::size_t worst = suffixes_.size();
    for (std::size_t k = 0; k < suffixes_.size(); ++k) {
      if (&suffixes_[k] == keep) continue;
      if (worst == suffixes_.size() || objective_.less(prefix_tree().node(suffixes_[worst].prefix_node).cost,
                                                      prefix_tree().node(suffixes_[k].prefix_node).cost))
        worst = k;
    }
    if (worst < suffixes_.size() &&
        prefix_tree().node(n).cost.violation < prefix_tree().node(suffixes_[worst].prefix_node).cost.violation) {
      suffixes_.erase(suffixes_.begin() + static_cast<long>(worst));
      start_suffix(n);
    }
  }

  const std::chrono::steady_clock::time_point t0_;
  const spec::Spec& spec_;
  const spec::PlannerOptions& options_;
  const automata::Buchi nba_;
  const RelaxedProduct product_;
  const Objective objective_;
  const World world_;
  const Termination stop_;
  const Progress& progress_;
  std::mt19937_64 rng_;
  const std::function<bool(int, int)> feasible_;  // transitions some point of the workspace can enable
  std::unique_ptr<Grower> prefix_;
  std::vector<SuffixSearch> suffixes_;
  std::optional<FreeSpace> space_;  // the bound's decomposition, kept for the witness
  ViolationBound bound_;
  WitnessPath witness_;
  bool witness_tried_ = false;
  int best_violation_ = std::numeric_limits<int>::max();  // of the best plan, for witness_when_stalled
  std::int64_t improved_at_ = 0;                           // the prefix iteration it last fell
  double prefix_until_ = 0.0;  // when grow_prefix ends (seconds since the start; +inf: never)
  Plan plan_;
  std::int64_t it_ = 0, prefix_it_ = 0, suffix_it_ = 0;
};

}  // namespace

Plan plan_tlrrt(const spec::Spec& spec, const automata::Buchi& nba, const spec::PlannerOptions& options,
                const geometry::CollisionChecker& checker, const Termination& stop, const Progress& progress) {
  validate(options);
  return TlRrtPlanner(spec, nba, options, checker, stop, progress).solve();
}

Plan plan_tlrrt(const spec::Spec& spec, const automata::Buchi& nba, const spec::PlannerOptions& options,
                const Termination& stop, const Progress& progress) {
  const geometry::FclCollisionChecker checker(spec.workspace);
  return plan_tlrrt(spec, nba, options, checker, stop, progress);
}

}  // namespace mvltl::planning
