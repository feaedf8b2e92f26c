#pragma once
/// \file request.hpp
/// One planning call of a spec, as every front end makes it (`mvplan plan`, the Python
/// binding `_core.plan`): the request's overrides of the planner options applied and checked,
/// the task automaton chosen, TL-RRT*, the plan's provenance.
///
/// Lifecycle (OMPL's SimpleSetup): construct a PlanSetup (overrides), setup() (the task
/// automaton), solve() (the search). solve() runs setup() when it was not called; callers call
/// setup() themselves to stop a translation their own way or to word its errors, and the free
/// function solve() does all three.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/planning/tlrrt.hpp"
#include "mvltl/spec/spec.hpp"

namespace mvltl::planning {

/// What a planning call asks beyond the spec. Every field is optional: unset, the spec's.
struct PlanRequest {
  // Overrides of the spec's planner options (same keys as spec::PlannerOptions).
  std::optional<std::uint64_t> seed;
  std::optional<std::int64_t> iterations;
  std::optional<double> time_limit;
  std::optional<bool> relax;
  /// > 0, or +inf: lexicographic (PlannerOptions::beta absent). -inf, 0 and NaN are errors.
  std::optional<double> beta;
  std::optional<double> step;
  std::optional<bool> certify;

  /// An LTL formula to plan for instead of spec.task.
  std::optional<std::string> task;
  /// HOA text of the automaton to plan with instead of a formula (excludes `task`).
  std::optional<std::string> nba_hoa;
};

/// Sets the overrides of `request` in spec.planner and checks every planner option
/// (spec::check_planner_options): throws std::invalid_argument naming the first one out of
/// its range. beta = +inf becomes the absent beta (lexicographic); any other beta is kept
/// and checked, so -inf is refused as 0 is.
void apply_overrides(spec::Spec& spec, const PlanRequest& request);

/// Where the task of `request` comes from, as the plan's provenance says it: "automaton"
/// (nba_hoa), "task" or "spec".
std::string task_source(const PlanRequest& request);

/// One planning call: the spec with the request's overrides, its automaton, the search.
class PlanSetup {
 public:
  /// Copies `spec` and applies the overrides (apply_overrides: std::invalid_argument).
  PlanSetup(const spec::Spec& spec, PlanRequest request);

  /// Chooses the task automaton (task_automaton: the request's HOA, its formula, or the
  /// spec's task), translated under the planner's time limit; polls `stop` while translating
  /// (true: automata::TranslationLimit "interrupted"). Throws as task_automaton. Does nothing
  /// once it has succeeded.
  void setup(const std::function<bool()>& stop = {});

  /// TL-RRT* (plan_tlrrt, which adds the planner's time limit to `stop`) with the automaton
  /// of setup(), run first (without a stop) when it was not. The plan's provenance names the
  /// spec and task_source(). Throws as plan_tlrrt.
  Plan solve(const Termination& stop = Termination::never(), const Progress& progress = {});

  /// The spec planned for: the overrides applied and, after setup(), the task planned for.
  const spec::Spec& spec() const { return spec_; }

 private:
  spec::Spec spec_;
  PlanRequest request_;
  std::optional<automata::Buchi> nba_;
};

/// PlanSetup(spec, request): setup() polling `stop`, then solve(stop, progress).
Plan solve(const spec::Spec& spec, const PlanRequest& request, const Termination& stop = Termination::never(),
           const Progress& progress = {});

}  // namespace mvltl::planning
