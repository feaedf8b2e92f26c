#pragma once
/// \file tlrrt.hpp
/// Minimum-violation TL-RRT* (Luo, Kantaros & Zavlanos 2021, on the relaxed product of the
/// paper's Def. 4): a prefix tree from the start to accepting product states, then suffix
/// trees that return to them. Edge weight: length + beta * violation (Def. 5), or
/// lexicographic (violation first) when beta is absent.
///
/// Lifecycle: construct with the workspace, automaton and options; solve() runs until the
/// termination condition or the iteration budget; the returned Plan is the best lasso found.
/// Deterministic for a given seed (and no time limit).
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/planning/plan.hpp"
#include "mvltl/spec/spec.hpp"

namespace mvltl::planning {

/// Polled by the planner loop (OMPL's PlannerTerminationCondition): true = stop.
class Termination {
 public:
  Termination() : stop_([] { return false; }) {}
  explicit Termination(std::function<bool()> stop) : stop_(std::move(stop)) {}
  static Termination after_seconds(double seconds);
  static Termination never() { return Termination(); }
  bool operator()() const { return stop_(); }
  Termination operator||(const Termination& other) const;

 private:
  std::function<bool()> stop_;
};

/// Called now and then from solve(): iterations done, the budget, and whether a lasso exists.
using Progress = std::function<void(std::int64_t done, std::int64_t budget, bool solved)>;

/// Plans for `spec` with the automaton `nba` (converted to state-based acceptance
/// internally; plan q indices refer to that automaton, written to Plan::automaton_hoa).
/// Throws std::invalid_argument on bad options (step <= 0, NaN, ...) and when the start
/// is not collision-free.
Plan plan_tlrrt(const spec::Spec& spec, const automata::Buchi& nba, const spec::PlannerOptions& options,
                const Termination& stop = Termination::never(), const Progress& progress = {});

/// The automaton to plan with: the HOA automaton `nba_hoa` (text) when given, else the
/// formula `task` when given, else spec.task. `task` (or the HOA's name) replaces spec.task.
/// Checks that the spec defines every AP the automaton reads. Throws automata::HoaError,
/// ltl::ParseError, spec::SpecError, std::invalid_argument (both given, > 64 APs).
automata::Buchi task_automaton(spec::Spec& spec, const std::optional<std::string>& task = std::nullopt,
                               const std::optional<std::string>& nba_hoa = std::nullopt);

/// Translates spec.task and plans with spec.planner.
Plan plan_spec(const spec::Spec& spec, const Termination& stop = Termination::never(), const Progress& progress = {});

}  // namespace mvltl::planning
