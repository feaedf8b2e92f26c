// The geometric workspace X of the paper (Def. 1, Def. 3): bounds, a spherical robot,
// obstacles and labelled regions. Plain data; the queries live in labels.hpp
// (L_X, label traces) and collision_checker.hpp (X_free).
#pragma once

#include "mvltl/geometry/shape.hpp"

#include <string>
#include <vector>

namespace mvltl::geometry {

/// A labelled region: the atomic proposition `name` holds exactly inside `shape`.
struct Region {
  std::string name;
  Shape shape;
};

bool operator==(const Region& a, const Region& b);

struct Workspace {
  int dimension = 2;                  ///< 2 or 3
  Aabb bounds;                        ///< the robot centre must stay inside (closed box)
  double robot_radius = 0.0;          ///< the robot is a ball of this radius (collision only)
  std::vector<Shape> obstacles;       ///< may overlap each other, the regions and the bounds
  std::vector<Region> regions;        ///< ordered as in the spec; names unique; may overlap
  std::string obstacle_label = "o";   ///< the AP that holds where the centre is inside an obstacle

  /// The region called `name`, or nullptr. Linear in the number of regions.
  const Region* find_region(const std::string& name) const;

  /// Every AP this workspace defines: region names in order, then the obstacle label.
  std::vector<std::string> ap_names() const;

  /// True when the robot centre p is inside the closed bounds (first `dimension` axes).
  bool in_bounds(const Point& p) const;
};

bool operator==(const Workspace& a, const Workspace& b);
inline bool operator!=(const Workspace& a, const Workspace& b) { return !(a == b); }

}  // namespace mvltl::geometry
