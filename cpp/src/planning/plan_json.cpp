// The plan JSON (DESIGN.md "Plan"). Keys, in this order:
//   formula, found, feasible, dimension, aps,
//   violation {prefix, suffix, total, lower_bound, minimal,
//              steps: [{segment, part, edge, required, label, cost, q, q_next}]},
//   certificate {computed, stopped, lower_bound, minimal, witness_violation, resolution, cells, zones,
//                witness_cells, bound_time_s, time_s},
//   cost {prefix_length, suffix_length, objective},
//   prefix / suffix: [{x, q, label}], segments: [{index, part, q, q_next, goal, goal_label,
//   waypoints, cost_to_go, violation}],
//   stats {iterations, prefix_iterations, suffix_iterations, nodes, time_s, first_solution_s,
//   first_solution_iteration, first_feasible_s, first_feasible_iteration}, automaton {hoa},
//   and, when Plan::provenance is set, provenance {spec, world, task, task_from, robot_radius}
//   (what the plan was made for; consumers compare it with their spec).
// Labels are lists of AP names (in `aps` order). Points have `dimension` coordinates.
// No plan (found == false): the same keys; prefix, suffix, segments and violation.steps are
// empty, feasible is false, and violation.{prefix, suffix, total} and the three costs are
// null. `lower_bound` is null when no certificate was computed (certify off) or when it proves
// that no plan exists (then certificate.computed is true); `minimal` is null without a bound. A non-finite number (an infinite objective) is written as null; so is an absent
// first_solution_* / first_feasible_* (no lasso, or none of violation 0).
#include "mvltl/planning/plan_json.hpp"

#include <cmath>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace mvltl::planning {
namespace {

using json = nlohmann::ordered_json;

json names(std::uint64_t label, const std::vector<std::string>& aps) {
  json out = json::array();
  for (std::size_t i = 0; i < aps.size() && i < 64; ++i)
    if (label >> i & 1u) out.push_back(aps[i]);
  return out;
}

json point(const Point& p, int dimension) {
  json out = json::array();
  for (int i = 0; i < dimension; ++i) out.push_back(p[i]);
  return out;
}

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json nodes(const std::vector<PathNode>& path, const std::vector<std::string>& aps, int dimension) {
  json out = json::array();
  for (const auto& n : path) {
    json j = json::object();
    j["x"] = point(n.x, dimension);
    j["q"] = n.q;
    j["label"] = names(n.label, aps);
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace

std::string plan_to_json(const Plan& plan, int dimension, int indent) {
  if (dimension != 2 && dimension != 3)
    throw std::invalid_argument("plan_to_json: dimension must be 2 or 3, got " + std::to_string(dimension));
  const auto& aps = plan.aps;
  json j = json::object();
  j["formula"] = plan.formula;
  j["found"] = plan.found;
  j["feasible"] = plan.found && plan.feasible;
  j["dimension"] = dimension;
  j["aps"] = aps;

  json steps = json::array();
  json violation = json::object();
  if (plan.found) {
    for (const auto& s : plan.violation_steps) {
      json st = json::object();
      st["segment"] = s.segment >= 0 ? json(s.segment) : json(nullptr);
      st["part"] = s.part;
      st["edge"] = s.edge;
      st["required"] = s.required;
      st["label"] = names(s.label, aps);
      st["cost"] = s.cost;
      st["q"] = s.q;
      st["q_next"] = s.q_next;
      steps.push_back(std::move(st));
    }
    violation["prefix"] = plan.violation_prefix;
    violation["suffix"] = plan.violation_suffix;
    violation["total"] = plan.violation_total();
  } else {
    violation["prefix"] = nullptr;
    violation["suffix"] = nullptr;
    violation["total"] = nullptr;
  }
  const Certificate& cert = plan.certificate;
  const json lower_bound = cert.lower_bound ? json(*cert.lower_bound) : json(nullptr);
  const json minimal = plan.found && cert.lower_bound ? json(plan.minimal()) : json(nullptr);
  violation["lower_bound"] = lower_bound;
  violation["minimal"] = minimal;
  violation["steps"] = std::move(steps);
  j["violation"] = std::move(violation);

  json certificate = json::object();
  certificate["computed"] = cert.computed;
  certificate["stopped"] = cert.stopped;
  certificate["lower_bound"] = lower_bound;
  certificate["minimal"] = minimal;
  certificate["witness_violation"] = cert.witness ? json(*cert.witness) : json(nullptr);
  certificate["resolution"] = number(cert.resolution);
  certificate["cells"] = cert.cells;
  certificate["zones"] = cert.zones;
  certificate["witness_cells"] = cert.witness_cells;
  certificate["bound_time_s"] = number(cert.bound_time_s);
  certificate["time_s"] = number(cert.time_s);
  j["certificate"] = std::move(certificate);

  json cost = json::object();
  cost["prefix_length"] = plan.found ? number(plan.prefix_length) : json(nullptr);
  cost["suffix_length"] = plan.found ? number(plan.suffix_length) : json(nullptr);
  cost["objective"] = plan.found ? number(plan.objective) : json(nullptr);
  j["cost"] = std::move(cost);

  j["prefix"] = plan.found ? nodes(plan.prefix, aps, dimension) : json::array();
  j["suffix"] = plan.found ? nodes(plan.suffix, aps, dimension) : json::array();

  json segments = json::array();
  if (plan.found) {
    for (const auto& s : plan.segments) {
      json sj = json::object();
      sj["index"] = s.index;
      sj["part"] = s.part;
      sj["q"] = s.q;
      sj["q_next"] = s.q_next;
      sj["goal"] = s.goal;
      sj["goal_label"] = names(s.goal_label, aps);
      json wp = json::array();
      for (const auto& p : s.waypoints) wp.push_back(point(p, dimension));
      sj["waypoints"] = std::move(wp);
      json ctg = json::array();
      for (double c : s.cost_to_go) ctg.push_back(number(c));
      sj["cost_to_go"] = std::move(ctg);
      sj["violation"] = s.violation;
      segments.push_back(std::move(sj));
    }
  }
  j["segments"] = std::move(segments);

  const auto& st = plan.stats;
  json stats = json::object();
  stats["iterations"] = st.iterations;
  stats["prefix_iterations"] = st.prefix_iterations;
  stats["suffix_iterations"] = st.suffix_iterations;
  stats["nodes"] = st.nodes;
  stats["time_s"] = number(st.time_s);
  stats["first_solution_s"] = st.first_solution_s ? number(*st.first_solution_s) : json(nullptr);
  stats["first_solution_iteration"] = st.first_solution_iteration ? json(*st.first_solution_iteration) : json(nullptr);
  stats["first_feasible_s"] = st.first_feasible_s ? number(*st.first_feasible_s) : json(nullptr);
  stats["first_feasible_iteration"] = st.first_feasible_iteration ? json(*st.first_feasible_iteration) : json(nullptr);
  j["stats"] = std::move(stats);

  json automaton = json::object();
  automaton["hoa"] = plan.automaton_hoa;
  j["automaton"] = std::move(automaton);

  if (const auto& p = plan.provenance)
    j["provenance"] = {{"spec", p->spec}, {"world", p->world}, {"task", p->task}, {"task_from", p->task_from},
                       {"robot_radius", number(p->robot_radius)}};

  // Replace invalid UTF-8 (an AP name from a hostile HOA file) instead of throwing.
  return j.dump(indent, ' ', false, json::error_handler_t::replace) + (indent >= 0 ? "\n" : "");
}

Provenance provenance_for(const spec::Spec& spec, const std::string& task_from) {
  if (task_from != "spec" && task_from != "task" && task_from != "automaton")
    throw std::invalid_argument("provenance_for: task_from must be spec, task or automaton, got " + task_from);
  return Provenance{spec.source, spec::world_fingerprint(spec), spec.task, task_from, spec.workspace.robot_radius};
}

}  // namespace mvltl::planning
