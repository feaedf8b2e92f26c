// spec_to_json: the normalised spec in the input schema (so it parses back to the same Spec).
#include "mvltl/spec/spec.hpp"

#include <nlohmann/json.hpp>

namespace mvltl::spec {
namespace {

using json = nlohmann::ordered_json;
using geometry::Point;
using geometry::Shape;
using geometry::ShapeKind;

json vec(const Point& p, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(p[i]);
  return a;
}

json shape_json(const Shape& s) {
  json j;
  j["type"] = geometry::kind_name(s.kind);
  switch (s.kind) {
    case ShapeKind::box:
      j["min"] = vec(s.min, s.dimension);
      j["max"] = vec(s.max, s.dimension);
      break;
    case ShapeKind::sphere:
      j["center"] = vec(s.center, s.dimension);
      j["radius"] = s.radius;
      break;
    case ShapeKind::cylinder:
      j["center"] = vec(s.center, 2);
      j["radius"] = s.radius;
      j["height"] = {s.zmin, s.zmax};
      break;
    case ShapeKind::polygon: {
      json vs = json::array();
      for (const auto& v : s.vertices) vs.push_back({v.x(), v.y()});
      j["vertices"] = vs;
      if (s.dimension == 3) j["height"] = {s.zmin, s.zmax};
      break;
    }
  }
  return j;
}

}  // namespace

std::string spec_to_json(const Spec& spec, int indent) {
  const auto& ws = spec.workspace;
  const int d = ws.dimension;
  json j;
  if (!spec.description.empty()) j["description"] = spec.description;
  j["dimension"] = d;
  json bounds = json::array();
  for (int i = 0; i < d; ++i) bounds.push_back({ws.bounds.min[i], ws.bounds.max[i]});
  j["bounds"] = bounds;
  j["robot"] = {{"radius", ws.robot_radius}};
  if (spec.start_region)
    j["start"] = *spec.start_region;
  else
    j["start"] = vec(spec.start, d);
  if (spec.start_label) j["start_label"] = {{"name", spec.start_label->name}, {"radius", spec.start_label->radius}};
  j["obstacle_label"] = ws.obstacle_label;
  json obstacles = json::array();
  for (const auto& o : ws.obstacles) obstacles.push_back(shape_json(o));
  j["obstacles"] = obstacles;
  json regions = json::object();
  for (const auto& r : ws.regions)
    if (!spec.start_label || r.name != spec.start_label->name) regions[r.name] = shape_json(r.shape);
  j["regions"] = regions;
  j["task"] = spec.task;
  const auto& p = spec.planner;
  json planner;
  if (p.step) planner["step"] = *p.step;
  planner["iterations"] = p.iterations;
  planner["seed"] = p.seed;
  planner["beta"] = p.beta ? json(*p.beta) : json(nullptr);
  planner["time_limit"] = p.time_limit ? json(*p.time_limit) : json(nullptr);
  planner["goal_bias"] = p.goal_bias;
  planner["rewire_factor"] = p.rewire_factor;
  planner["suffix_weight"] = p.suffix_weight;
  planner["relax"] = p.relax;
  planner["certify"] = p.certify;
  planner["bound_resolution"] = p.bound_resolution ? json(*p.bound_resolution) : json(nullptr);
  planner["bound_iterations"] = p.bound_iterations ? json(*p.bound_iterations) : json(nullptr);
  planner["suffix_trees"] = p.suffix_trees;
  planner["prefix_time_share"] = p.prefix_time_share;
  planner["refine_goal_bias"] = p.refine_goal_bias;
  planner["max_automaton_states"] = p.max_automaton_states;
  j["planner"] = planner;
  return j.dump(indent);
}

}  // namespace mvltl::spec
