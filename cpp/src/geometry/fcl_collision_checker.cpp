#include "mvltl/geometry/fcl_collision_checker.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <Eigen/Geometry>

#include "mvltl/geometry/box_tree.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

namespace mvltl::geometry {

struct FclCollisionChecker::Impl {
  struct Obstacle {
    std::shared_ptr<const fcl::CollisionGeometryd> geometry;
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    Aabb box;  // tight box of the original (unextruded) shape
  };

  int dimension = 2;
  Aabb bounds;
  double radius = 0.0;
  fcl::Sphered ball{0.0};
  std::vector<Obstacle> obstacles;
  // The obstacles' boxes, indexed past kIndexFrom obstacles: a query tests the obstacles near it,
  // in their order (the first hit is the same obstacle as a full scan's).
  static constexpr std::size_t kIndexFrom = 32;
  BoxTree index;

  // Calls hit(i) for the obstacles whose box overlaps q, in index order, until it returns true.
  template <class Hit>
  std::optional<std::size_t> first_of(const Aabb& q, Hit&& hit) const {
    if (index.size() == 0) {
      for (std::size_t i = 0; i < obstacles.size(); ++i)
        if (overlaps(q, obstacles[i].box) && hit(i)) return i;
      return std::nullopt;
    }
    std::vector<std::size_t> near;
    index.overlapping(q, [&](std::size_t i) { near.push_back(i); });
    std::sort(near.begin(), near.end());
    for (const std::size_t i : near)
      if (hit(i)) return i;
    return std::nullopt;
  }

  bool overlaps(const Aabb& q, const Aabb& o) const {
    for (int i = 0; i < dimension; ++i)
      if (q.max[i] < o.min[i] || q.min[i] > o.max[i]) return false;
    return true;
  }

  bool in_bounds(const Point& p) const {
    for (int i = 0; i < dimension; ++i)
      if (!(p[i] >= bounds.min[i] && p[i] <= bounds.max[i])) return false;
    return true;
  }

  Point planar(const Point& p) const { return dimension == 2 ? Point(p.x(), p.y(), 0.0) : p; }

  static bool collide(const fcl::CollisionGeometryd& g, const fcl::Transform3d& pose, const Obstacle& o) {
    fcl::CollisionRequestd request;  // boolean answer: 1 contact, no contact details
    fcl::CollisionResultd result;
    return fcl::collide(&g, pose, o.geometry.get(), o.pose, request, result) > 0;
  }

  // A point robot (radius 0) is decided with the exact closed-set tests of shape.hpp:
  // there GJK's tolerance would let a path graze a face that the obstacle label (also
  // closed, labels.hpp) marks, so the planner could see "o" on a "free" edge.
  std::vector<Shape> exact;  // the obstacles, when radius == 0

  std::optional<std::size_t> first_hit(const Point& p_in) const {
    const Point p = planar(p_in);
    const Aabb q{p - Point::Constant(radius), p + Point::Constant(radius)};
    if (!exact.empty()) return first_of(q, [&](std::size_t i) { return contains(exact[i], p); });
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.translation() = p;
    return first_of(q, [&](std::size_t i) { return collide(ball, pose, obstacles[i]); });
  }

  std::optional<std::size_t> first_hit(const Point& a_in, const Point& b_in) const {
    const Point a = planar(a_in), b = planar(b_in);
    const Point d = b - a;
    const double length = d.norm();
    if (length == 0.0) return first_hit(a);
    const Aabb q{a.cwiseMin(b) - Point::Constant(radius), a.cwiseMax(b) + Point::Constant(radius)};
    if (!exact.empty()) return first_of(q, [&](std::size_t i) { return segment_interval(exact[i], a, b).has_value(); });
    // The swept ball is the capsule around the segment (fcl's capsule axis is its local z).
    const fcl::Capsuled capsule(radius, length);
    fcl::Transform3d pose = fcl::Transform3d::Identity();
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Point::UnitZ(), d).toRotationMatrix();
    pose.translation() = 0.5 * (a + b);
    return first_of(q, [&](std::size_t i) { return collide(capsule, pose, obstacles[i]); });
  }
};

namespace {

// An fcl::Convex prism over a counter-clockwise polygon, z in [z0, z1].
std::shared_ptr<const fcl::CollisionGeometryd> make_prism(const std::vector<Eigen::Vector2d>& poly,
                                                         double z0, double z1) {
  const int n = static_cast<int>(poly.size());
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& v : poly) vertices->emplace_back(v.x(), v.y(), z0);
  for (const auto& v : poly) vertices->emplace_back(v.x(), v.y(), z1);
  // Faces as (count, indices...), counter-clockwise seen from outside.
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(n);  // bottom, normal -z: reversed order
  for (int i = n - 1; i >= 0; --i) faces->push_back(i);
  faces->push_back(n);  // top, normal +z
  for (int i = 0; i < n; ++i) faces->push_back(n + i);
  for (int i = 0; i < n; ++i) {  // sides: (b_i, b_i+1, t_i+1, t_i) has the outward normal
    const int j = (i + 1) % n;
    faces->insert(faces->end(), {4, i, j, n + j, n + i});
  }
  return std::make_shared<fcl::Convexd>(vertices, n + 2, faces);
}

}  // namespace

FclCollisionChecker::FclCollisionChecker(const Workspace& ws) {
  if (ws.dimension != 2 && ws.dimension != 3) throw std::invalid_argument("dimension must be 2 or 3");
  if (!std::isfinite(ws.robot_radius) || ws.robot_radius < 0.0)
    throw std::invalid_argument("robot radius must be finite and >= 0");
  auto impl = std::make_shared<Impl>();
  impl->dimension = ws.dimension;
  impl->bounds = ws.bounds;
  impl->radius = ws.robot_radius;
  impl->ball = fcl::Sphered(ws.robot_radius);

  // 2D extrusion depth: the query shapes lie within |z| <= radius; a slab a few times
  // thicker than that and than the workspace keeps GJK well conditioned.
  const double extent = (ws.bounds.max - ws.bounds.min).head(ws.dimension).norm();
  const double depth = 4.0 * ws.robot_radius + 2.0 * extent + 1.0;

  for (const Shape& s : ws.obstacles) {
    validate(s);
    if (s.dimension != ws.dimension) throw std::invalid_argument("obstacle dimension differs from the workspace's");
    Impl::Obstacle o;
    o.box = bounding_box(s);
    const bool flat = ws.dimension == 2;
    switch (s.kind) {
      case ShapeKind::box: {
        Point size = s.max - s.min;
        Point mid = 0.5 * (s.min + s.max);
        if (flat) size.z() = depth, mid.z() = 0.0;
        o.geometry = std::make_shared<fcl::Boxd>(size);
        o.pose.translation() = mid;
        break;
      }
      case ShapeKind::sphere:
        if (flat)
          o.geometry = std::make_shared<fcl::Cylinderd>(s.radius, depth);
        else
          o.geometry = std::make_shared<fcl::Sphered>(s.radius);
        o.pose.translation() = s.center;
        break;
      case ShapeKind::cylinder:
        o.geometry = std::make_shared<fcl::Cylinderd>(s.radius, s.zmax - s.zmin);
        o.pose.translation() = Point(s.center.x(), s.center.y(), 0.5 * (s.zmin + s.zmax));
        break;
      case ShapeKind::polygon:
        o.geometry = flat ? make_prism(s.vertices, -0.5 * depth, 0.5 * depth) : make_prism(s.vertices, s.zmin, s.zmax);
        break;
    }
    impl->obstacles.push_back(std::move(o));
    if (ws.robot_radius == 0.0) impl->exact.push_back(s);
  }
  if (impl->obstacles.size() > Impl::kIndexFrom) {
    std::vector<Aabb> boxes;
    boxes.reserve(impl->obstacles.size());
    for (const auto& o : impl->obstacles) boxes.push_back(o.box);
    impl->index = BoxTree(boxes, ws.dimension);
  }
  impl_ = std::move(impl);
}

bool FclCollisionChecker::point_free(const Point& p) const {
  return impl_->in_bounds(p) && !impl_->first_hit(p);
}

bool FclCollisionChecker::segment_free(const Point& a, const Point& b) const {
  return impl_->in_bounds(a) && impl_->in_bounds(b) && !impl_->first_hit(a, b);
}

std::optional<std::size_t> FclCollisionChecker::colliding_obstacle(const Point& p) const {
  return impl_->first_hit(p);
}

std::optional<std::size_t> FclCollisionChecker::colliding_obstacle(const Point& a, const Point& b) const {
  return impl_->first_hit(a, b);
}

double FclCollisionChecker::robot_radius() const { return impl_->radius; }
int FclCollisionChecker::dimension() const { return impl_->dimension; }

}  // namespace mvltl::geometry
