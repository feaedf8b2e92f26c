// Shapes of the workspace: obstacles and labelled regions (DESIGN.md, "Workspace + task").
//
// A Shape is plain data (box, sphere, vertical cylinder, convex polygon / prism) plus the
// exact geometric queries the labelling function L_X of the paper (Def. 1) needs: point
// containment and the parameter interval along which a straight segment lies inside the
// shape. Every shape is convex, so that interval is a single closed interval.
//
// Coordinates: a Point is an Eigen::Vector3d in both dimensions. In a 2D workspace the z
// component is ignored by every query here (callers may leave it 0); shapes of a 2D
// workspace are planar (box: x/y extents, sphere: a disc, polygon: a convex polygon).
//
// Shapes are closed sets: points on the boundary are inside. All functions are pure and
// thread safe.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace mvltl::geometry {

/// A workspace point; z is ignored (treat as 0) in 2D.
using Point = Eigen::Vector3d;

/// Axis-aligned bounding box; in 2D min.z() == max.z() == 0.
struct Aabb {
  Point min = Point::Zero();
  Point max = Point::Zero();
};

/// Closed parameter interval [t0, t1] of a segment a + t (b - a), 0 <= t0 <= t1 <= 1.
struct Interval {
  double t0 = 0.0;
  double t1 = 0.0;
};

enum class ShapeKind { box, sphere, cylinder, polygon };

/// The spec-file name of a kind: "box", "sphere", "cylinder", "polygon".
const char* kind_name(ShapeKind kind);

/// One convex shape. Build it with the validating factories below; the fields are public
/// data for the bindings and the JSON writer. Which fields a kind uses:
///  - box:      min, max (corners; min < max on every axis of the dimension)
///  - sphere:   center, radius (a disc in 2D, a ball in 3D)
///  - cylinder: center (x, y; z = 0), radius, zmin, zmax (3D only, axis along z)
///  - polygon:  vertices (convex, counter-clockwise, no repeated vertex); in 3D a prism
///              over [zmin, zmax]
struct Shape {
  ShapeKind kind = ShapeKind::box;
  int dimension = 2;
  Point min = Point::Zero();
  Point max = Point::Zero();
  Point center = Point::Zero();
  double radius = 0.0;
  double zmin = 0.0;
  double zmax = 0.0;
  std::vector<Eigen::Vector2d> vertices;

  /// Factories. Each throws std::invalid_argument with a short message (no key path) on
  /// a bad dimension, a non-finite number, min >= max, a radius <= 0, or a polygon that
  /// has fewer than 3 vertices, repeated vertices, zero area or is not convex. A clockwise
  /// polygon is stored reversed (counter-clockwise).
  static Shape box(int dimension, const Point& min, const Point& max);
  static Shape sphere(int dimension, const Point& center, double radius);
  static Shape cylinder(const Eigen::Vector2d& center, double radius, double zmin, double zmax);
  static Shape polygon(const std::vector<Eigen::Vector2d>& vertices);  // 2D
  static Shape prism(const std::vector<Eigen::Vector2d>& vertices, double zmin, double zmax);  // 3D
};

/// Re-checks the invariants the factories establish (for shapes built field by field);
/// throws std::invalid_argument.
void validate(const Shape& shape);

/// Exact, closed: true when p is inside or on the boundary.
bool contains(const Shape& shape, const Point& p);

/// The point of the closed shape nearest to p (p itself inside); in 2D its z is p's.
Point closest_point(const Shape& shape, const Point& p);

/// Exact Euclidean distance from p to the closed shape (0 inside or on the boundary). The
/// distance to a convex set is a convex function of p: its maximum over a box is at a
/// corner (what the cell decomposition of planning/free_space.hpp relies on).
double distance(const Shape& shape, const Point& p);

/// The closed sub-interval of [0, 1] on which a + t (b - a) is inside the shape, or
/// nothing. Exact up to rounding (slab clipping for boxes and cylinder/prism caps, the
/// quadratic for spheres and cylinder walls, half-plane clipping for polygon edges).
/// A tangent touch gives a zero-length interval. a == b gives [0, 1] or nothing.
std::optional<Interval> segment_interval(const Shape& shape, const Point& a, const Point& b);

/// Tight axis-aligned bounding box (z = [0, 0] in 2D).
Aabb bounding_box(const Shape& shape);

/// A representative inner point: box centre, sphere/cylinder centre (mid-height in 3D),
/// polygon area centroid (mid-height for a prism). Used for `start: <region name>`.
Point centre(const Shape& shape);

bool operator==(const Shape& a, const Shape& b);
inline bool operator!=(const Shape& a, const Shape& b) { return !(a == b); }

}  // namespace mvltl::geometry
