// bench_ompl_rrtstar: iteration rate of OMPL 1.5's RRT* and of our TL-RRT* (plan_tlrrt) on
// the same spec, same collision checker, same iteration budgets; JSON on stdout.
//
// OMPL side: ompl::geometric::RRTstar on a 2D RealVectorStateSpace with the spec's bounds,
// range = the spec's steering step, default goal bias (0.05), k-nearest rewiring (OMPL's
// default), path-length objective with no cost threshold (so it never stops early), goal =
// the centre of a region (--goal, default: the first region; threshold 1e-3). State validity
// is our geometry::FclCollisionChecker::point_free on the workspace loaded with
// spec::load_spec. Motion validation, two variants (both reported unless --motion says otherwise):
//   "segment":  a custom ompl::base::MotionValidator calling FclCollisionChecker::segment_free
//               (the exact swept-volume test our planner uses: the like-for-like baseline);
//   "discrete": OMPL's DiscreteMotionValidator (point checks every
//               longest-valid-segment-fraction x maximum extent = 1% of the diagonal).
// Termination: a PlannerTerminationCondition that is true once RRTstar::numIterations()
// reaches the budget. Each budget is a separate run from scratch (OMPL's global seed is set
// once from --seed, so the runs differ in their samples).
//
// Our side: plan_tlrrt on the spec's task (or --task), relax on, the same budgets as the
// `iterations` option (the budget of each tree: for a task whose suffix is trivial, as task a
// of the reference workspace, that is the prefix tree alone). Rate = stats.iterations /
// stats.time_s (wall) and stats.iterations / CPU seconds of the call. --time-cap S stops a
// run of ours after S seconds (reported with "capped": true and the iterations it did).
// --goal-bias P overrides the spec's planner.goal_bias (0: unbiased TL-RRT*).
//
// --first-plan K: also seeds 0..K-1 of plan_tlrrt at --fp-iterations (a list: budget of seed i,
// the last one repeated), reporting the C++ PlanStats
// (first_solution_* and first_feasible_*), used by benchmarks/planner.py when the plan JSON
// does not carry first_feasible_s.
//
//   build/bench_ompl_rrtstar examples/unit_square.yaml --budgets 1000,10000,100000
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include "mvltl/automata/translate.hpp"
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/planning/tlrrt.hpp"
#include "mvltl/spec/spec.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using json = nlohmann::json;

namespace {

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class FclValidity final : public ob::StateValidityChecker {
 public:
  FclValidity(const ob::SpaceInformationPtr& si, const mvltl::geometry::FclCollisionChecker& c)
      : ob::StateValidityChecker(si), checker_(c) {}
  bool isValid(const ob::State* s) const override {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return checker_.point_free(mvltl::geometry::Point(v->values[0], v->values[1], 0.0));
  }

 private:
  const mvltl::geometry::FclCollisionChecker& checker_;
};

// The exact swept-segment test of our planner, as an OMPL motion validator.
class SegmentMotionValidator final : public ob::MotionValidator {
 public:
  SegmentMotionValidator(const ob::SpaceInformationPtr& si, const mvltl::geometry::FclCollisionChecker& c)
      : ob::MotionValidator(si), checker_(c) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = checker_.segment_free(point(a), point(b));
    if (ok) ++valid_; else ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    // Only used by lazy planners; RRT* does not call it. Conservative: last valid = a.
    const bool ok = checkMotion(a, b);
    if (!ok) {
      if (last.first) si_->copyState(last.first, a);
      last.second = 0.0;
    }
    return ok;
  }

 private:
  static mvltl::geometry::Point point(const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return {v->values[0], v->values[1], 0.0};
  }
  const mvltl::geometry::FclCollisionChecker& checker_;
};

json ompl_run(const mvltl::spec::Spec& spec, const mvltl::geometry::FclCollisionChecker& checker,
              const mvltl::geometry::Point& goal, long budget, const std::string& motion) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  for (int i = 0; i < 2; ++i) {
    bounds.setLow(i, spec.workspace.bounds.min[i]);
    bounds.setHigh(i, spec.workspace.bounds.max[i]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<FclValidity>(si, checker));
  if (motion == "segment") si->setMotionValidator(std::make_shared<SegmentMotionValidator>(si, checker));
  else si->setMotionValidator(std::make_shared<ob::DiscreteMotionValidator>(si));
  si->setup();
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal_state(space);
  start[0] = spec.start[0];
  start[1] = spec.start[1];
  goal_state[0] = goal[0];
  goal_state[1] = goal[1];
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal_state, 1e-3);
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(ob::Cost(0.0));  // never "satisfied": run the whole budget
  pdef->setOptimizationObjective(objective);
  auto planner = std::make_shared<og::RRTstar>(si);
  planner->setRange(*spec.planner.step);
  planner->setProblemDefinition(pdef);

  const double w0 = wall_now(), c0 = cpu_now();
  planner->setup();
  // Checkpoints: wall/CPU time when the iteration count passes 90% and 100% of the budget,
  // for the local rate near the end (the cumulative rate averages over the small tree).
  const long mark = budget - budget / 10;
  double w_mark = 0, c_mark = 0;
  long at_mark = -1;
  ob::PlannerTerminationCondition ptc([&] {
    const long n = static_cast<long>(planner->numIterations());
    if (at_mark < 0 && n >= mark) { at_mark = n; w_mark = wall_now(); c_mark = cpu_now(); }
    return n >= budget;
  });
  const ob::PlannerStatus status = planner->solve(ptc);
  const double wall = wall_now() - w0, cpu = cpu_now() - c0;
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  json r;
  r["budget"] = budget;
  r["iterations"] = planner->numIterations();
  r["vertices"] = data.numVertices();
  r["time_s"] = wall;
  r["cpu_s"] = cpu;
  r["iterations_per_s"] = planner->numIterations() / wall;
  r["iterations_per_cpu_s"] = planner->numIterations() / cpu;
  const long tail = static_cast<long>(planner->numIterations()) - at_mark;
  if (at_mark >= 0 && tail > 0) {
    r["tail_iterations_per_s"] = tail / std::max(1e-12, (w0 + wall) - w_mark);
    r["tail_iterations_per_cpu_s"] = tail / std::max(1e-12, (c0 + cpu) - c_mark);
  }
  r["solved"] = static_cast<bool>(status) && pdef->hasExactSolution();
  r["best_cost"] = planner->bestCost().value();
  return r;
}

json ours_run(const mvltl::spec::Spec& spec, const mvltl::automata::Buchi& nba, long budget, std::uint64_t seed,
              std::optional<double> time_cap = std::nullopt) {
  mvltl::spec::PlannerOptions opt = spec.planner;
  opt.iterations = budget;
  opt.seed = seed;
  opt.relax = true;
  opt.time_limit.reset();
  // The cap goes in as the external Termination, not as options.time_limit (which would
  // give the prefix tree only a third of it).
  const auto stop = time_cap ? mvltl::planning::Termination::after_seconds(*time_cap) : mvltl::planning::Termination::never();
  // Local rate near the end of the prefix phase from the progress callback (every 256 its).
  const long mark = budget - budget / 10;
  double c_mark = 0, w_mark = 0;
  long at_mark = -1, last_done = 0;
  double c_last = 0, w_last = 0;
  auto progress = [&](std::int64_t done, std::int64_t, bool) {
    if (at_mark < 0 && done >= mark) { at_mark = done; c_mark = cpu_now(); w_mark = wall_now(); }
    if (done <= budget) { last_done = done; c_last = cpu_now(); w_last = wall_now(); }
  };
  const double w0 = wall_now(), c0 = cpu_now();
  const mvltl::planning::Plan plan = mvltl::planning::plan_tlrrt(spec, nba, opt, stop, progress);
  const double wall = wall_now() - w0, cpu = cpu_now() - c0;
  const auto& st = plan.stats;
  json r;
  r["budget"] = budget;
  r["seed"] = seed;
  r["iterations"] = st.iterations;
  r["prefix_iterations"] = st.prefix_iterations;
  r["suffix_iterations"] = st.suffix_iterations;
  r["nodes"] = st.nodes;
  r["time_s"] = st.time_s;
  r["call_time_s"] = wall;
  r["cpu_s"] = cpu;
  r["iterations_per_s"] = st.time_s > 0 ? st.iterations / st.time_s : 0.0;
  r["iterations_per_cpu_s"] = cpu > 0 ? st.iterations / cpu : 0.0;
  if (at_mark >= 0 && last_done > at_mark && c_last > c_mark) {
    r["tail_iterations_per_s"] = (last_done - at_mark) / (w_last - w_mark);
    r["tail_iterations_per_cpu_s"] = (last_done - at_mark) / (c_last - c_mark);
  }
  r["capped"] = st.iterations < budget;  // stopped by --time-cap before the budget
  r["found"] = plan.found;
  r["violation"] = plan.violation_total();
  r["prefix_length"] = plan.prefix_length;
  r["suffix_length"] = plan.suffix_length;
  auto opt_num = [](const auto& o) { return o ? json(*o) : json(nullptr); };
  r["first_solution_s"] = opt_num(st.first_solution_s);
  r["first_solution_iteration"] = opt_num(st.first_solution_iteration);
  r["first_feasible_s"] = opt_num(st.first_feasible_s);
  r["first_feasible_iteration"] = opt_num(st.first_feasible_iteration);
  return r;
}

std::vector<long> parse_list(const std::string& s) {
  std::vector<long> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(std::stol(item));
  return out;
}

constexpr const char* kUsage =
    "usage: bench_ompl_rrtstar [SPEC] [--task LTL] [--budgets 1000,10000,100000] [--goal REGION]\n"
    "                          [--motion segment|discrete|both] [--seed N] [--skip-ompl] [--skip-ours]\n"
    "                          [--first-plan K] [--fp-iterations N[,N...]] [--goal-bias P] [--time-cap S]\n"
    "SPEC defaults to examples/unit_square.yaml. JSON on stdout.\n";

}  // namespace

int main(int argc, char** argv) {
  std::string spec_path = "examples/unit_square.yaml", task, goal_region, motion = "both";
  std::vector<long> budgets{1000, 10000, 100000};
  unsigned seed = 1;
  bool skip_ompl = false, skip_ours = false;
  int first_plan = 0;
  std::vector<long> fp_iterations{2000};
  std::optional<double> goal_bias, time_cap;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "bench_ompl_rrtstar: %s needs a value\n%s", a.c_str(), kUsage); std::exit(2); }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") { std::fputs(kUsage, stdout); return 0; }
    else if (a == "--task") task = value();
    else if (a == "--budgets") budgets = parse_list(value());
    else if (a == "--goal") goal_region = value();
    else if (a == "--motion") motion = value();
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(value()));
    else if (a == "--skip-ompl") skip_ompl = true;
    else if (a == "--skip-ours") skip_ours = true;
    else if (a == "--first-plan") first_plan = std::stoi(value());
    else if (a == "--fp-iterations") fp_iterations = parse_list(value());
    else if (a == "--goal-bias") goal_bias = std::stod(value());
    else if (a == "--time-cap") time_cap = std::stod(value());
    else if (!a.empty() && a[0] == '-') { std::fprintf(stderr, "bench_ompl_rrtstar: unknown option %s\n%s", a.c_str(), kUsage); return 2; }
    else spec_path = a;
  }
  if (motion != "segment" && motion != "discrete" && motion != "both") {
    std::fprintf(stderr, "bench_ompl_rrtstar: --motion must be segment, discrete or both\n");
    return 2;
  }
  try {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // OMPL's INFO lines would go to stdout
    ompl::RNG::setSeed(seed);  // once, before any OMPL sampler exists (later calls are refused)
    mvltl::spec::Spec spec = mvltl::spec::load_spec(spec_path);
    if (spec.workspace.dimension != 2) throw std::runtime_error("only 2D specs are supported");
    if (!task.empty()) spec.task = task;
    if (goal_bias) spec.planner.goal_bias = *goal_bias;
    const mvltl::geometry::FclCollisionChecker checker(spec.workspace);
    json out;
    out["spec"] = spec_path;
    out["task"] = spec.task;
    out["step"] = *spec.planner.step;
    out["goal_bias"] = spec.planner.goal_bias;
    out["time_cap_s"] = time_cap ? json(*time_cap) : json(nullptr);
    out["hardware_concurrency"] = std::thread::hardware_concurrency();
    if (!skip_ompl) {
      if (spec.workspace.regions.empty()) throw std::runtime_error("the spec has no region to use as the goal");
      const mvltl::geometry::Region* region = goal_region.empty() ? &spec.workspace.regions.front() : spec.workspace.find_region(goal_region);
      if (!region) throw std::runtime_error("no region " + goal_region);
      const mvltl::geometry::Point goal = mvltl::geometry::centre(region->shape);
      out["ompl_goal"] = {{"region", region->name}, {"x", {goal[0], goal[1]}}};
      std::vector<std::string> variants;
      if (motion == "both" || motion == "segment") variants.push_back("segment");
      if (motion == "both" || motion == "discrete") variants.push_back("discrete");
      for (const auto& v : variants) {
        json runs = json::array();
        for (long b : budgets) {
          runs.push_back(ompl_run(spec, checker, goal, b, v));
          std::fprintf(stderr, "ompl rrt* (%s) %ld: %.3f s\n", v.c_str(), b, runs.back()["time_s"].get<double>());
        }
        out["ompl_rrtstar_" + v] = runs;
      }
    }
    const mvltl::automata::Buchi nba = mvltl::automata::translate(spec.task);
    mvltl::spec::check_task_aps(spec, nba.aps());
    if (!skip_ours) {
      json runs = json::array();
      for (long b : budgets) {
        runs.push_back(ours_run(spec, nba, b, seed, time_cap));
        std::fprintf(stderr, "tlrrt %ld: %.3f s\n", b, runs.back()["time_s"].get<double>());
      }
      out["tlrrt"] = runs;
    }
    if (first_plan > 0) {
      json runs = json::array();
      for (int s = 0; s < first_plan; ++s) {
        const long b = fp_iterations.empty() ? 2000 : fp_iterations[std::min<std::size_t>(static_cast<std::size_t>(s), fp_iterations.size() - 1)];
        runs.push_back(ours_run(spec, nba, b, static_cast<std::uint64_t>(s)));
      }
      out["first_plan"] = runs;
    }
    std::cout << out.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_ompl_rrtstar: %s\n", e.what());
    return 1;
  }
  return 0;
}
