// Minimum-violation TL-RRT* (see tlrrt.hpp): the prefix and suffix phases, suffix closing,
// lasso extraction. The trees are in product_tree.hpp, their growth in grower.hpp.
#include "mvltl/planning/tlrrt.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "mvltl/automata/io.hpp"
#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/geometry/labels.hpp"
#include "mvltl/planning/decompose.hpp"
#include "mvltl/planning/guide.hpp"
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
using detail::Node;
using detail::Position;
using detail::SegmentInfo;
using detail::Tree;
using detail::World;
using detail::Grower;
using detail::geometric_feasibility;
using detail::guiding_distances;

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

automata::Buchi task_automaton(spec::Spec& spec, const std::optional<std::string>& task,
                               const std::optional<std::string>& nba_hoa) {
  if (task && nba_hoa) throw std::invalid_argument("a task formula and an automaton exclude each other");
  if (nba_hoa) {
    automata::Buchi nba = automata::from_hoa(*nba_hoa);
    spec::check_task_aps(spec, nba.aps());
    spec.task = nba.name();  // the formula the automaton came from, if its HOA names it
    spec.task_line = spec.task_column = 0;
    return nba;
  }
  if (task) {
    spec.task = *task;
    spec.task_line = spec.task_column = 0;
  }
  const ltl::Formula f = ltl::parse(spec.task);
  spec::check_task_aps(spec, ltl::atomic_propositions(f));
  return automata::translate(f);
}

Plan plan_spec(const spec::Spec& spec_in, const Termination& stop, const Progress& progress) {
  spec::Spec spec = spec_in;
  const automata::Buchi nba = task_automaton(spec);
  return plan_tlrrt(spec, nba, spec.planner, stop, progress);
}

}  // namespace mvltl::planning
