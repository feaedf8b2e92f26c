#include "mvltl/geometry/shape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace mvltl::geometry {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void require_dimension(int dimension) {
  if (dimension != 2 && dimension != 3) fail("dimension must be 2 or 3");
}

void require_finite(const Point& p, int dimension, const char* what) {
  for (int i = 0; i < dimension; ++i)
    if (!std::isfinite(p[i])) fail(std::string(what) + " must be finite");
}

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) fail(std::string(what) + " must be finite");
}

void require_radius(double r) {
  require_finite(r, "radius");
  if (r <= 0.0) fail("radius must be positive");
}

void require_height(double zmin, double zmax) {
  require_finite(zmin, "height");
  require_finite(zmax, "height");
  if (!(zmin < zmax)) fail("height [zmin, zmax] must have zmin < zmax");
}

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

double signed_area(const std::vector<Eigen::Vector2d>& v) {
  double twice = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) twice += cross(v[i], v[(i + 1) % v.size()]);
  return 0.5 * twice;
}

// Validates a convex polygon and returns it counter-clockwise.
std::vector<Eigen::Vector2d> checked_polygon(std::vector<Eigen::Vector2d> v) {
  const std::size_t n = v.size();
  if (n < 3) fail("a polygon needs at least 3 vertices");
  double scale = 0.0;
  for (const auto& p : v) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) fail("polygon vertices must be finite");
    scale = std::max({scale, std::abs(p.x()), std::abs(p.y())});
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (v[i] == v[j]) {
        std::ostringstream os;
        os << "polygon vertices " << i << " and " << j << " are the same point";
        fail(os.str());
      }
  const double area = signed_area(v);
  const double tol = 1e-12 * std::max(scale * scale, 1e-300);
  if (std::abs(area) <= tol) fail("polygon has zero area (collinear vertices)");
  if (area < 0.0) std::reverse(v.begin(), v.end());
  // Convex (and simple): every vertex lies left of, or on, every edge. O(n^2), n is small;
  // unlike a turn-sign test this also rejects self-intersecting stars.
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = v[(i + 1) % n] - v[i];
    for (std::size_t j = 0; j < n; ++j)
      if (cross(e, v[j] - v[i]) < -tol) fail("polygon is not convex");
  }
  return v;
}

// Clips [t0, t1] to where lo <= a + t d <= hi (one axis). False when empty.
bool clip_slab(double a, double d, double lo, double hi, double& t0, double& t1) {
  if (d == 0.0) return a >= lo && a <= hi;
  double ta = (lo - a) / d;
  double tb = (hi - a) / d;
  if (ta > tb) std::swap(ta, tb);
  t0 = std::max(t0, ta);
  t1 = std::min(t1, tb);
  return t0 <= t1;
}

// Clips [t0, t1] to where |(a + t d) - c|^2 <= r^2 over the first `axes` coordinates.
bool clip_ball(const Point& a, const Point& d, const Point& c, double r, int axes, double& t0,
               double& t1) {
  double qa = 0.0, qb = 0.0, qc = -r * r;
  for (int i = 0; i < axes; ++i) {
    const double f = a[i] - c[i];
    qa += d[i] * d[i];
    qb += 2.0 * f * d[i];
    qc += f * f;
  }
  if (qa == 0.0) return qc <= 0.0;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return false;
  // Numerically stable roots (no cancellation between -b and sqrt(disc)).
  const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
  double r1 = q / qa;
  double r2 = q != 0.0 ? qc / q : r1;
  if (r1 > r2) std::swap(r1, r2);
  t0 = std::max(t0, r1);
  t1 = std::min(t1, r2);
  return t0 <= t1;
}

// Clips [t0, t1] to the counter-clockwise convex polygon (x, y only).
bool clip_polygon(const std::vector<Eigen::Vector2d>& v, const Point& a, const Point& d, double& t0,
                  double& t1) {
  const Eigen::Vector2d a2(a.x(), a.y()), d2(d.x(), d.y());
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = v[(i + 1) % n] - v[i];
    const double g0 = cross(e, a2 - v[i]);  // >= 0 inside this edge's half-plane
    const double gd = cross(e, d2);
    if (gd == 0.0) {
      if (g0 < 0.0) return false;
      continue;
    }
    const double t = -g0 / gd;
    if (gd > 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

bool polygon_contains(const std::vector<Eigen::Vector2d>& v, const Point& p) {
  const Eigen::Vector2d p2(p.x(), p.y());
  for (std::size_t i = 0; i < v.size(); ++i)
    if (cross(v[(i + 1) % v.size()] - v[i], p2 - v[i]) < 0.0) return false;
  return true;
}

}  // namespace

const char* kind_name(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::box: return "box";
    case ShapeKind::sphere: return "sphere";
    case ShapeKind::cylinder: return "cylinder";
    case ShapeKind::polygon: return "polygon";
  }
  return "?";
}

Shape Shape::box(int dimension, const Point& min, const Point& max) {
  require_dimension(dimension);
  require_finite(min, dimension, "min");
  require_finite(max, dimension, "max");
  for (int i = 0; i < dimension; ++i)
    if (!(min[i] < max[i])) {
      static const char* axis = "xyz";
      fail(std::string("min must be < max on every axis (axis ") + axis[i] + ")");
    }
  Shape s;
  s.kind = ShapeKind::box;
  s.dimension = dimension;
  s.min = min;
  s.max = max;
  if (dimension == 2) s.min.z() = s.max.z() = 0.0;
  return s;
}

Shape Shape::sphere(int dimension, const Point& center, double radius) {
  require_dimension(dimension);
  require_finite(center, dimension, "center");
  require_radius(radius);
  Shape s;
  s.kind = ShapeKind::sphere;
  s.dimension = dimension;
  s.center = center;
  if (dimension == 2) s.center.z() = 0.0;
  s.radius = radius;
  return s;
}

Shape Shape::cylinder(const Eigen::Vector2d& center, double radius, double zmin, double zmax) {
  require_finite(Point(center.x(), center.y(), 0.0), 2, "center");
  require_radius(radius);
  require_height(zmin, zmax);
  Shape s;
  s.kind = ShapeKind::cylinder;
  s.dimension = 3;
  s.center = Point(center.x(), center.y(), 0.0);
  s.radius = radius;
  s.zmin = zmin;
  s.zmax = zmax;
  return s;
}

Shape Shape::polygon(const std::vector<Eigen::Vector2d>& vertices) {
  Shape s;
  s.kind = ShapeKind::polygon;
  s.dimension = 2;
  s.vertices = checked_polygon(vertices);
  return s;
}

Shape Shape::prism(const std::vector<Eigen::Vector2d>& vertices, double zmin, double zmax) {
  require_height(zmin, zmax);
  Shape s;
  s.kind = ShapeKind::polygon;
  s.dimension = 3;
  s.vertices = checked_polygon(vertices);
  s.zmin = zmin;
  s.zmax = zmax;
  return s;
}

void validate(const Shape& s) {
  switch (s.kind) {
    case ShapeKind::box: (void)Shape::box(s.dimension, s.min, s.max); break;
    case ShapeKind::sphere: (void)Shape::sphere(s.dimension, s.center, s.radius); break;
    case ShapeKind::cylinder:
      if (s.dimension != 3) fail("a cylinder exists only in 3D (use a sphere for a disc in 2D)");
      (void)Shape::cylinder(s.center.head<2>(), s.radius, s.zmin, s.zmax);
      break;
    case ShapeKind::polygon:
      require_dimension(s.dimension);
      if (s.dimension == 3) require_height(s.zmin, s.zmax);
      if (checked_polygon(s.vertices) != s.vertices)
        fail("polygon vertices must be stored counter-clockwise");
      break;
  }
}

bool contains(const Shape& s, const Point& p) {
  switch (s.kind) {
    case ShapeKind::box:
      for (int i = 0; i < s.dimension; ++i)
        if (p[i] < s.min[i] || p[i] > s.max[i]) return false;
      return true;
    case ShapeKind::sphere: {
      double d2 = 0.0;
      for (int i = 0; i < s.dimension; ++i) d2 += (p[i] - s.center[i]) * (p[i] - s.center[i]);
      return d2 <= s.radius * s.radius;
    }
    case ShapeKind::cylinder: {
      const double dx = p.x() - s.center.x(), dy = p.y() - s.center.y();
      return p.z() >= s.zmin && p.z() <= s.zmax && dx * dx + dy * dy <= s.radius * s.radius;
    }
    case ShapeKind::polygon:
      if (s.dimension == 3 && (p.z() < s.zmin || p.z() > s.zmax)) return false;
      return polygon_contains(s.vertices, p);
  }
  return false;
}

namespace {

// The point of the convex counter-clockwise polygon nearest to q (q itself inside).
Eigen::Vector2d polygon_closest(const std::vector<Eigen::Vector2d>& v, const Eigen::Vector2d& q) {
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d nearest = q;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d e = v[(i + 1) % v.size()] - a;
    if (e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x()) < 0) inside = false;
    const Eigen::Vector2d on = a + std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0) * e;
    if (const double d = (on - q).squaredNorm(); d < best) best = d, nearest = on;
  }
  return inside ? q : nearest;
}

}  // namespace

Point closest_point(const Shape& s, const Point& p) {
  Point out = p;
  switch (s.kind) {
    case ShapeKind::box:
      for (int i = 0; i < s.dimension; ++i) out[i] = std::clamp(p[i], s.min[i], s.max[i]);
      return out;
    case ShapeKind::sphere: {
      Point d = Point::Zero();
      for (int i = 0; i < s.dimension; ++i) d[i] = p[i] - s.center[i];
      const double n = d.norm();
      if (n <= s.radius) return out;
      for (int i = 0; i < s.dimension; ++i) out[i] = s.center[i] + d[i] * (s.radius / n);
      return out;
    }
    case ShapeKind::cylinder: {  // disc x interval: the nearest points of the factors combine
      const Eigen::Vector2d d(p.x() - s.center.x(), p.y() - s.center.y());
      const double n = d.norm();
      if (n > s.radius) out.head<2>() = Eigen::Vector2d(s.center.x(), s.center.y()) + d * (s.radius / n);
      out.z() = std::clamp(p.z(), s.zmin, s.zmax);
      return out;
    }
    case ShapeKind::polygon:
      out.head<2>() = polygon_closest(s.vertices, Eigen::Vector2d(p.x(), p.y()));
      if (s.dimension == 3) out.z() = std::clamp(p.z(), s.zmin, s.zmax);
      return out;
  }
  return out;
}

double distance(const Shape& s, const Point& p) { return (closest_point(s, p) - p).norm(); }

std::optional<Interval> segment_interval(const Shape& s, const Point& a, const Point& b) {
  const Point d = b - a;
  double t0 = 0.0, t1 = 1.0;
  bool hit = true;
  switch (s.kind) {
    case ShapeKind::box:
      for (int i = 0; hit && i < s.dimension; ++i) hit = clip_slab(a[i], d[i], s.min[i], s.max[i], t0, t1);
      break;
    case ShapeKind::sphere: hit = clip_ball(a, d, s.center, s.radius, s.dimension, t0, t1); break;
    case ShapeKind::cylinder:
      hit = clip_slab(a.z(), d.z(), s.zmin, s.zmax, t0, t1) && clip_ball(a, d, s.center, s.radius, 2, t0, t1);
      break;
    case ShapeKind::polygon:
      if (s.dimension == 3) hit = clip_slab(a.z(), d.z(), s.zmin, s.zmax, t0, t1);
      hit = hit && clip_polygon(s.vertices, a, d, t0, t1);
      break;
  }
  if (!hit || t0 > t1) return std::nullopt;
  return Interval{t0, t1};
}

Aabb bounding_box(const Shape& s) {
  Aabb box;
  switch (s.kind) {
    case ShapeKind::box: box.min = s.min; box.max = s.max; break;
    case ShapeKind::sphere:
      box.min = s.center - Point::Constant(s.radius);
      box.max = s.center + Point::Constant(s.radius);
      break;
    case ShapeKind::cylinder:
      box.min = Point(s.center.x() - s.radius, s.center.y() - s.radius, s.zmin);
      box.max = Point(s.center.x() + s.radius, s.center.y() + s.radius, s.zmax);
      break;
    case ShapeKind::polygon:
      box.min = Point(s.vertices[0].x(), s.vertices[0].y(), s.zmin);
      box.max = box.min;
      for (const auto& v : s.vertices) {
        box.min.x() = std::min(box.min.x(), v.x());
        box.min.y() = std::min(box.min.y(), v.y());
        box.max.x() = std::max(box.max.x(), v.x());
        box.max.y() = std::max(box.max.y(), v.y());
      }
      box.max.z() = s.zmax;
      break;
  }
  if (s.dimension == 2) box.min.z() = box.max.z() = 0.0;
  return box;
}

Point centre(const Shape& s) {
  switch (s.kind) {
    case ShapeKind::box: return 0.5 * (s.min + s.max);
    case ShapeKind::sphere: return s.center;
    case ShapeKind::cylinder: return Point(s.center.x(), s.center.y(), 0.5 * (s.zmin + s.zmax));
    case ShapeKind::polygon: {
      // Area centroid, relative to vertex 0 to limit cancellation.
      const Eigen::Vector2d o = s.vertices[0];
      double area2 = 0.0;
      Eigen::Vector2d acc = Eigen::Vector2d::Zero();
      for (std::size_t i = 1; i + 1 < s.vertices.size(); ++i) {
        const Eigen::Vector2d p = s.vertices[i] - o, q = s.vertices[i + 1] - o;
        const double w = cross(p, q);
        area2 += w;
        acc += w * (p + q) / 3.0;
      }
      const Eigen::Vector2d c = o + acc / area2;
      return Point(c.x(), c.y(), s.dimension == 3 ? 0.5 * (s.zmin + s.zmax) : 0.0);
    }
  }
  return Point::Zero();
}

bool operator==(const Shape& a, const Shape& b) {
  return a.kind == b.kind && a.dimension == b.dimension && a.min == b.min && a.max == b.max &&
         a.center == b.center && a.radius == b.radius && a.zmin == b.zmin && a.zmax == b.zmax &&
         a.vertices == b.vertices;
}

}  // namespace mvltl::geometry
