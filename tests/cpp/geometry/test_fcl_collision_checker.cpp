// FclCollisionChecker against an independent reference: exact point-to-shape distances
// written here, evaluated densely along segments. A segment is decided by the reference
// only when the margin is clear of the sampling error (distance is 1-Lipschitz along the
// segment), so the comparison is rigorous, not statistical.
#include "mvltl/geometry/fcl_collision_checker.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

using mvltl::geometry::FclCollisionChecker;
using mvltl::geometry::Point;
using mvltl::geometry::Shape;
using mvltl::geometry::ShapeKind;
using mvltl::geometry::Workspace;
using V2 = Eigen::Vector2d;

namespace {

double seg_dist2d(const V2& p, const V2& a, const V2& b) {
  const V2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// Signed Euclidean distance from p to the shape (negative inside: minus the depth),
// written independently of the library.
double signed_distance(const Shape& s, const Point& p) {
  const int dim = s.dimension;
  switch (s.kind) {
    case ShapeKind::box: {
      double sq = 0, depth = INFINITY;
      for (int i = 0; i < dim; ++i) {
        const double e = std::max({s.min[i] - p[i], 0.0, p[i] - s.max[i]});
        sq += e * e;
        depth = std::min({depth, p[i] - s.min[i], s.max[i] - p[i]});
      }
      return sq > 0 ? std::sqrt(sq) : -depth;
    }
    case ShapeKind::sphere: {
      double sq = 0;
      for (int i = 0; i < dim; ++i) sq += (p[i] - s.center[i]) * (p[i] - s.center[i]);
      return std::sqrt(sq) - s.radius;
    }
    case ShapeKind::cylinder: {
      const double radial = std::hypot(p.x() - s.center.x(), p.y() - s.center.y()) - s.radius;
      const double axial = std::max(s.zmin - p.z(), p.z() - s.zmax);
      if (radial <= 0 && axial <= 0) return std::max(radial, axial);
      return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
    }
    case ShapeKind::polygon: {
      const V2 q(p.x(), p.y());
      const auto& v = s.vertices;
      bool inside = true;
      double d = INFINITY;
      for (std::size_t i = 0; i < v.size(); ++i) {
        const V2 a = v[i], b = v[(i + 1) % v.size()];
        const V2 e = b - a, w = q - a;
        if (e.x() * w.y() - e.y() * w.x() < 0) inside = false;
        d = std::min(d, seg_dist2d(q, a, b));
      }
      const double planar = inside ? -d : d;  // convex: the nearest edge point is the boundary's
      if (dim == 2) return planar;
      const double axial = std::max(s.zmin - p.z(), p.z() - s.zmax);
      if (planar <= 0 && axial <= 0) return std::max(planar, axial);
      return std::hypot(std::max(planar, 0.0), std::max(axial, 0.0));
    }
  }
  return INFINITY;
}

double clearance(const Workspace& ws, const Point& p) {
  double d = INFINITY;
  for (const auto& o : ws.obstacles) d = std::min(d, signed_distance(o, p));
  return d - ws.robot_radius;
}

Shape random_obstacle(std::mt19937& rng, int dim) {
  std::uniform_real_distribution<double> u(0.0, 10.0), s(0.2, 1.2);
  const int k = std::uniform_int_distribution<int>(0, dim == 2 ? 2 : 3)(rng);
  const Point c(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
  if (k == 0) {
    const Point h(s(rng), s(rng), s(rng));
    return Shape::box(dim, c - h, c + h);
  }
  if (k == 1) return Shape::sphere(dim, c, s(rng));
  if (k == 2) {
    const int n = std::uniform_int_distribution<int>(3, 6)(rng);
    std::vector<double> ang;
    for (int i = 0; i < n; ++i) ang.push_back(std::uniform_real_distribution<double>(0, 2 * M_PI)(rng));
    std::sort(ang.begin(), ang.end());
    const double r = s(rng);
    std::vector<V2> v;
    for (double a : ang) v.emplace_back(c.x() + r * std::cos(a), c.y() + 0.7 * r * std::sin(a));
    try {
      return dim == 2 ? Shape::polygon(v) : Shape::prism(v, c.z() - s(rng), c.z() + s(rng));
    } catch (const std::invalid_argument&) {
      return Shape::sphere(dim, c, 0.5);
    }
  }
  return Shape::cylinder(V2(c.x(), c.y()), s(rng), c.z() - s(rng), c.z() + s(rng));
}

Workspace random_workspace(std::mt19937& rng, int dim, double radius, int n_obstacles) {
  Workspace ws;
  ws.dimension = dim;
  ws.bounds.min = Point::Zero();
  ws.bounds.max = dim == 2 ? Point(10, 10, 0) : Point(10, 10, 10);
  ws.robot_radius = radius;
  for (int i = 0; i < n_obstacles; ++i) ws.obstacles.push_back(random_obstacle(rng, dim));
  return ws;
}

Point random_point(std::mt19937& rng, int dim) {
  std::uniform_real_distribution<double> u(0.0, 10.0);
  return Point(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
}

}  // namespace

TEST_CASE("point and segment checks match an exact-distance reference", "[geometry]") {
  const int dim = GENERATE(2, 3);
  const double radius = GENERATE(0.0, 0.05, 0.3);
  std::mt19937 rng(static_cast<unsigned>(100 * dim + 1000 * radius));
  const Workspace ws = random_workspace(rng, dim, radius, dim == 2 ? 25 : 40);
  const FclCollisionChecker checker(ws);
  const double margin = 1e-5;  // FCL's GJK tolerance is 1e-6
  const double h = 2e-3;        // reference sampling step along a segment

  int decided_points = 0, free_points = 0;
  for (int i = 0; i < 3000; ++i) {
    const Point p = random_point(rng, dim);
    const double c = clearance(ws, p);
    if (std::abs(c) < margin) continue;
    ++decided_points;
    free_points += c > 0;
    INFO("point " << p.transpose() << " clearance " << c);
    CHECK(checker.point_free(p) == (c > 0));
  }
  CHECK(free_points > 100);
  CHECK(decided_points - free_points > 100);

  int decided = 0, free_segments = 0;
  for (int i = 0; i < 1500; ++i) {
    const Point a = random_point(rng, dim);
    // Mostly short segments (planner steps), some long ones.
    Point b = i % 5 == 0 ? random_point(rng, dim) : a + 1.5 * (random_point(rng, dim) / 10.0 - Point::Constant(0.5));
    if (dim == 2) b.z() = 0;
    for (int k = 0; k < dim; ++k) b[k] = std::clamp(b[k], 0.0, 10.0);
    const double len = (b - a).norm();
    const int n = std::max(2, static_cast<int>(std::ceil(len / h)) + 1);
    double lo = INFINITY;
    for (int k = 0; k < n; ++k) lo = std::min(lo, clearance(ws, a + (b - a) * (double(k) / (n - 1))));
    const double step = len / (n - 1);
    bool expected;
    if (lo < -margin)
      expected = false;  // a sample is in collision
    else if (lo - 0.5 * step > margin)
      expected = true;  // the true minimum is at least lo - step/2
    else
      continue;
    ++decided;
    free_segments += expected;
    INFO("segment " << a.transpose() << " -> " << b.transpose() << " sampled clearance " << lo);
    CHECK(checker.segment_free(a, b) == expected);
  }
  CHECK(free_segments > 100);
  CHECK(decided - free_segments > 100);
}

TEST_CASE("thin walls are not stepped over", "[geometry]") {
  Workspace ws;
  ws.dimension = 2;
  ws.bounds.max = Point(10, 10, 0);
  ws.robot_radius = GENERATE(0.0, 0.1);
  ws.obstacles.push_back(Shape::box(2, Point(5, 0, 0), Point(5.001, 10, 0)));
  const FclCollisionChecker checker(ws);
  CHECK_FALSE(checker.segment_free(Point(1, 5, 0), Point(9, 5.3, 0)));
  CHECK(checker.segment_free(Point(1, 5, 0), Point(4.5, 5.3, 0)) == (ws.robot_radius < 0.499));
  CHECK(checker.point_free(Point(4.8, 5, 0)));
  CHECK(checker.colliding_obstacle(Point(1, 5, 0), Point(9, 5, 0)) == std::optional<std::size_t>(0));
  CHECK_FALSE(checker.colliding_obstacle(Point(1, 5, 0)));
}

TEST_CASE("robot radius inflates obstacles; the centre must stay in bounds", "[geometry]") {
  Workspace ws;
  ws.dimension = 3;
  ws.bounds.max = Point(4, 4, 4);
  ws.robot_radius = 0.5;
  ws.obstacles.push_back(Shape::sphere(3, Point(2, 2, 2), 1.0));
  ws.obstacles.push_back(Shape::cylinder(V2(0.5, 3.5), 0.2, 0.0, 1.0));
  const FclCollisionChecker checker(ws);
  CHECK_FALSE(checker.point_free(Point(2, 2, 3.4)));  // 1.4 < 1.5
  CHECK(checker.point_free(Point(2, 2, 3.6)));
  CHECK(checker.point_free(Point(4, 4, 4)));           // on the bounds: inside (closed)
  CHECK_FALSE(checker.point_free(Point(4.01, 2, 2)));  // centre outside
  CHECK_FALSE(checker.segment_free(Point(3.5, 3.5, 3.5), Point(3.5, 3.5, 4.5)));
  CHECK_FALSE(checker.point_free(Point(0.5, 3.5, 1.4)));  // above the cylinder by 0.4 < 0.5
  CHECK(checker.point_free(Point(0.5, 3.5, 1.6)));
  CHECK(checker.segment_free(Point(0.5, 0.5, 3.7), Point(3.5, 0.5, 3.7)));
  CHECK_FALSE(checker.segment_free(Point(0.1, 2, 2), Point(3.9, 2, 2)));  // through the ball
  CHECK(checker.segment_free(Point(1, 1, 1), Point(1, 1, 1)) == checker.point_free(Point(1, 1, 1)));
}

TEST_CASE("2D: z of the query points is ignored", "[geometry]") {
  Workspace ws;
  ws.dimension = 2;
  ws.bounds.max = Point(10, 10, 0);
  ws.robot_radius = 0.2;
  ws.obstacles.push_back(Shape::polygon({V2(4, 4), V2(6, 4), V2(5, 6)}));
  ws.obstacles.push_back(Shape::sphere(2, Point(8, 8, 0), 1.0));
  const FclCollisionChecker checker(ws);
  CHECK_FALSE(checker.point_free(Point(5, 4.5, 3)));
  CHECK_FALSE(checker.point_free(Point(8, 6.9, -2)));
  CHECK(checker.point_free(Point(8, 6.7, 0)));
  CHECK_FALSE(checker.segment_free(Point(1, 5, 5), Point(9, 5, -5)));
}

TEST_CASE("queries are thread safe", "[geometry]") {
  std::mt19937 rng(7);
  const Workspace ws = random_workspace(rng, 2, 0.1, 30);
  const FclCollisionChecker checker(ws);
  std::vector<std::pair<Point, Point>> segs;
  for (int i = 0; i < 2000; ++i) segs.emplace_back(random_point(rng, 2), random_point(rng, 2));
  std::vector<char> serial;
  for (const auto& s : segs) serial.push_back(checker.segment_free(s.first, s.second));
  std::atomic<int> mismatches{0};
  const FclCollisionChecker copy = checker;  // copies share the immutable geometry
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      const FclCollisionChecker& c = t % 2 ? copy : checker;
      for (std::size_t i = 0; i < segs.size(); ++i)
        if (c.segment_free(segs[i].first, segs[i].second) != bool(serial[i])) ++mismatches;
    });
  for (auto& t : threads) t.join();
  CHECK(mismatches == 0);
}
