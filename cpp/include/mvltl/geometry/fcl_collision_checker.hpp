// CollisionChecker for a ball-shaped robot, built on FCL 0.7.
//
// Method (why it is exact and fast):
//  - A point query collides the robot ball (fcl::Sphere of the robot radius) with each
//    obstacle whose bounding box it overlaps.
//  - A segment query collides the volume the ball sweeps along a -> b, which is exactly a
//    capsule (fcl::Capsule of the robot radius whose axis is the segment), with each
//    obstacle whose bounding box overlaps the capsule's. One narrow-phase query per nearby
//    obstacle decides the whole segment: no resolution to choose, nothing thin is stepped
//    over. The alternatives are worse: sampling at spacing <= radius/2 costs
//    length/(radius/2) queries and still needs a distance query to be safe (and degenerates
//    for a point robot); fcl::continuousCollide with a translational motion runs
//    conservative advancement, i.e. an iterated distance loop per obstacle, to find a time
//    of contact we do not need.
//  - Bounds: the robot centre must stay inside the closed bounds. Bounds are a convex box,
//    so a segment is inside when its end points are.
//  - 2D: everything is embedded in the plane z = 0. Obstacles are extruded along z (box ->
//    fcl::Box, disc -> fcl::Cylinder, convex polygon -> fcl::Convex prism) far enough that
//    the ball and the capsule, which lie within |z| <= radius, meet them only through their
//    planar cross-section, so the 3D test equals the 2D one.
//  - 3D: box -> fcl::Box, sphere -> fcl::Sphere, cylinder -> fcl::Cylinder, prism ->
//    fcl::Convex.
//  - Touching (distance == radius) counts as a collision, up to FCL's GJK tolerance
//    (1e-6) for radius > 0: configurations within about that distance of contact may go
//    either way. (For radius > 0 the obstacle label, which needs the centre inside an
//    obstacle, can then never hold on a free edge: the margin is the radius.)
//  - A robot radius of 0 (a point robot) is decided with the exact closed-set tests of
//    shape.hpp (contains / segment_interval) instead of FCL: then "free" is exactly "the
//    obstacle label holds nowhere on the segment", with no GJK tolerance at faces, so a
//    planner never sees the obstacle label on an edge this checker accepted.
//
// Cost: O(#obstacles) bounding-box tests per query plus one FCL narrow-phase query per
// overlapping obstacle. Thread safe: all members are immutable after construction and
// FCL's narrow phase is called with per-call solver objects.
#pragma once

#include "mvltl/geometry/collision_checker.hpp"
#include "mvltl/geometry/workspace.hpp"

#include <cstddef>
#include <memory>
#include <optional>

namespace mvltl::geometry {

class FclCollisionChecker final : public CollisionChecker {
 public:
  /// Copies what it needs from `workspace` (bounds, radius, obstacles); the workspace may
  /// be destroyed afterwards. Throws std::invalid_argument for a negative or non-finite
  /// robot radius or an invalid obstacle.
  /// Copies are cheap and share the immutable FCL geometry.
  explicit FclCollisionChecker(const Workspace& workspace);

  bool point_free(const Point& p) const override;
  bool segment_free(const Point& a, const Point& b) const override;

  /// Index (into Workspace::obstacles) of the first obstacle the robot at p touches, or
  /// nothing. Ignores the bounds. For error messages and diagnostics.
  std::optional<std::size_t> colliding_obstacle(const Point& p) const;

  /// Same for the robot swept along a -> b.
  std::optional<std::size_t> colliding_obstacle(const Point& a, const Point& b) const;

  double robot_radius() const;
  int dimension() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace mvltl::geometry
