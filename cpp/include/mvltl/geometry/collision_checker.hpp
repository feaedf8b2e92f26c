// The collision-checking concept the planner depends on (STYLE.md: one small interface per
// concept, like OMPL's StateValidityChecker). It decides membership of X_free and the
// G-WTS transition relation of the paper (Def. 3: "the straight line connecting x to x'
// is collision-free").
#pragma once

#include "mvltl/geometry/shape.hpp"

namespace mvltl::geometry {

class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;

  /// True when the robot centred at p is inside the workspace bounds and does not touch
  /// any obstacle. Must be thread safe (const, no shared mutable state).
  virtual bool point_free(const Point& p) const = 0;

  /// True when the robot moving in a straight line from a to b (both included) stays
  /// inside the bounds and touches no obstacle: the swept volume is tested, not samples.
  /// Must be thread safe.
  virtual bool segment_free(const Point& a, const Point& b) const = 0;
};

}  // namespace mvltl::geometry
