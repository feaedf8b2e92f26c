// One planning call of a spec (see request.hpp).
#include "mvltl/planning/request.hpp"

#include <cmath>
#include <utility>

#include "mvltl/planning/plan_json.hpp"
#include "mvltl/planning/task.hpp"

namespace mvltl::planning {

void apply_overrides(spec::Spec& spec, const PlanRequest& request) {
  spec::PlannerOptions& o = spec.planner;
  if (request.seed) o.seed = *request.seed;
  if (request.iterations) o.iterations = *request.iterations;
  if (request.time_limit) o.time_limit = *request.time_limit;
  if (request.relax) o.relax = *request.relax;
  if (request.beta) {
    const double b = *request.beta;
    o.beta = std::isinf(b) && b > 0 ? std::nullopt : std::optional<double>(b);
  }
  if (request.step) o.step = *request.step;
  if (request.certify) o.certify = *request.certify;
  spec::check_planner_options(spec);
}

std::string task_source(const PlanRequest& request) {
  return request.nba_hoa ? "automaton" : request.task ? "task" : "spec";
}

PlanSetup::PlanSetup(const spec::Spec& spec, PlanRequest request) : spec_(spec), request_(std::move(request)) {
  apply_overrides(spec_, request_);
}

void PlanSetup::setup(const std::function<bool()>& stop) {
  if (!nba_) nba_ = task_automaton(spec_, request_.task, request_.nba_hoa, stop);
}

Plan PlanSetup::solve(const Termination& stop, const Progress& progress) {
  setup();
  Plan plan = plan_tlrrt(spec_, *nba_, spec_.planner, stop, progress);
  plan.provenance = provenance_for(spec_, task_source(request_));
  return plan;
}

Plan solve(const spec::Spec& spec, const PlanRequest& request, const Termination& stop, const Progress& progress) {
  PlanSetup setup(spec, request);
  setup.setup([&stop] { return stop(); });
  return setup.solve(stop, progress);
}

}  // namespace mvltl::planning
