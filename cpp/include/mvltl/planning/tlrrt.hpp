#pragma once
/// \file tlrrt.hpp
/// Minimum-violation TL-RRT* (Luo, Kantaros & Zavlanos 2021, on the relaxed product of the
/// paper's Def. 4): a prefix tree from the start to accepting product states, then suffix
/// trees that return to them. Edge weight: length + beta * violation (Def. 5), or
/// lexicographic (violation first) when beta is absent.
///
/// Before the trees, the violation certificate (certificate.hpp) bounds the violation from
/// below and seeds the trees with a roadmap witness; the plan carries both (Plan::certificate).
/// The search runs until the termination condition or the iteration budget (extended while
/// the plan is above its bound); the returned Plan is the best lasso found, never worse than
/// the witness. Deterministic for a given seed (and no time limit).
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "mvltl/automata/buchi.hpp"
#include "mvltl/geometry/collision_checker.hpp"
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

/// The automaton is larger than a planner budget (PlannerOptions::max_automaton_states):
/// thrown by plan_tlrrt before anything is built for it. An input error like
/// the other std::invalid_argument of plan_tlrrt (mvplan: exit 2; Python: PlannerLimitError,
/// a ValueError).
class PlannerLimit : public std::invalid_argument {
 public:
  PlannerLimit(std::string limit, std::int64_t size, std::int64_t bound, const std::string& message)
      : std::invalid_argument(message), limit_(std::move(limit)), size_(size), bound_(bound) {}
  const std::string& limit() const { return limit_; }  ///< the option's key, e.g. "max_automaton_states"
  std::int64_t size() const { return size_; }           ///< what was measured (states)
  std::int64_t bound() const { return bound_; }         ///< the option's value

 private:
  std::string limit_;
  std::int64_t size_, bound_;
};

/// Called now and then from solve(): iterations done, the budget, and whether a lasso exists.
using Progress = std::function<void(std::int64_t done, std::int64_t budget, bool solved)>;

/// Plans for `spec` with the automaton `nba` (converted to state-based acceptance
/// internally; plan q indices refer to that automaton, written to Plan::automaton_hoa).
/// Collisions are decided by `checker` (FCL's, geometry/fcl_collision_checker.hpp, in the
/// overload without it). Throws std::invalid_argument on bad options (step <= 0, NaN, ...)
/// and when the start is not collision-free, PlannerLimit when the automaton (given, or
/// state-based) has more than options.max_automaton_states states. Memory and time per
/// iteration grow with the tree and with the out-degree of the automaton states its nodes
/// are in, not with the automaton's total size (docs/planner.md, "Data structures").
Plan plan_tlrrt(const spec::Spec& spec, const automata::Buchi& nba, const spec::PlannerOptions& options,
                const geometry::CollisionChecker& checker, const Termination& stop = Termination::never(),
                const Progress& progress = {});
Plan plan_tlrrt(const spec::Spec& spec, const automata::Buchi& nba, const spec::PlannerOptions& options,
                const Termination& stop = Termination::never(), const Progress& progress = {});

}  // namespace mvltl::planning
