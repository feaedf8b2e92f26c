#include "mvltl/geometry/workspace.hpp"

namespace mvltl::geometry {

bool operator==(const Region& a, const Region& b) { return a.name == b.name && a.shape == b.shape; }

const Region* Workspace::find_region(const std::string& name) const {
  for (const auto& r : regions)
    if (r.name == name) return &r;
  return nullptr;
}

std::vector<std::string> Workspace::ap_names() const {
  std::vector<std::string> names;
  names.reserve(regions.size() + 1);
  for (const auto& r : regions) names.push_back(r.name);
  names.push_back(obstacle_label);
  return names;
}

bool Workspace::in_bounds(const Point& p) const {
  for (int i = 0; i < dimension; ++i)
    if (!(p[i] >= bounds.min[i] && p[i] <= bounds.max[i])) return false;  // NaN is out
  return true;
}

bool operator==(const Workspace& a, const Workspace& b) {
  return a.dimension == b.dimension && a.bounds.min == b.bounds.min && a.bounds.max == b.bounds.max &&
         a.robot_radius == b.robot_radius && a.obstacles == b.obstacles && a.regions == b.regions &&
         a.obstacle_label == b.obstacle_label;
}

}  // namespace mvltl::geometry
