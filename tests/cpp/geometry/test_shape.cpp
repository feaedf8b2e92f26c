// Shapes: factories' validation, containment, segment intervals (against dense sampling),
// bounding boxes and centres.
#include "mvltl/geometry/shape.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <stdexcept>

using mvltl::geometry::Point;
using mvltl::geometry::Shape;
using mvltl::geometry::ShapeKind;
using V2 = Eigen::Vector2d;

TEST_CASE("shape factories reject bad input", "[geometry]") {
  const double nan = std::nan("");
  CHECK_THROWS_AS(Shape::box(2, Point(1, 0, 0), Point(0, 1, 0)), std::invalid_argument);
  CHECK_THROWS_AS(Shape::box(2, Point(0, 0, 0), Point(0, 1, 0)), std::invalid_argument);  // empty
  CHECK_THROWS_AS(Shape::box(4, Point(0, 0, 0), Point(1, 1, 1)), std::invalid_argument);
  CHECK_THROWS_AS(Shape::box(3, Point(0, 0, nan), Point(1, 1, 1)), std::invalid_argument);
  CHECK_NOTHROW(Shape::box(2, Point(0, 0, 5), Point(1, 1, 5)));  // z ignored in 2D
  CHECK_THROWS_AS(Shape::sphere(2, Point(0, 0, 0), 0.0), std::invalid_argument);
  CHECK_THROWS_AS(Shape::sphere(2, Point(0, 0, 0), -1.0), std::invalid_argument);
  CHECK_THROWS_AS(Shape::sphere(3, Point(0, 0, 0), INFINITY), std::invalid_argument);
  CHECK_THROWS_AS(Shape::cylinder(V2(0, 0), 1.0, 2.0, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(Shape::polygon({V2(0, 0), V2(1, 0)}), std::invalid_argument);
  CHECK_THROWS_AS(Shape::polygon({V2(0, 0), V2(1, 0), V2(2, 0)}), std::invalid_argument);  // zero area
  CHECK_THROWS_AS(Shape::polygon({V2(0, 0), V2(1, 0), V2(1, 0), V2(0, 1)}), std::invalid_argument);
  // Non-convex (an arrow head) and a self-intersecting star whose turns all agree.
  CHECK_THROWS_AS(Shape::polygon({V2(0, 0), V2(2, 1), V2(0, 2), V2(1, 1)}), std::invalid_argument);
  std::vector<V2> star;
  for (int k = 0; k < 5; ++k) star.emplace_back(std::cos(k * 4 * M_PI / 5), std::sin(k * 4 * M_PI / 5));
  CHECK_THROWS_AS(Shape::polygon(star), std::invalid_argument);
  CHECK_THROWS_AS(Shape::prism({V2(0, 0), V2(1, 0), V2(0, 1)}, 1.0, 1.0), std::invalid_argument);
}

TEST_CASE("clockwise polygons are stored counter-clockwise", "[geometry]") {
  const Shape cw = Shape::polygon({V2(0, 0), V2(0, 1), V2(1, 1), V2(1, 0)});
  const Shape ccw = Shape::polygon({V2(1, 0), V2(1, 1), V2(0, 1), V2(0, 0)});
  CHECK(cw.vertices.front() == V2(1, 0));
  CHECK(cw == ccw);
  CHECK_NOTHROW(validate(cw));
  Shape bad = cw;
  std::reverse(bad.vertices.begin(), bad.vertices.end());
  CHECK_THROWS_AS(validate(bad), std::invalid_argument);
}

TEST_CASE("containment is closed and follows the dimension", "[geometry]") {
  const Shape box2 = Shape::box(2, Point(0, 0, 0), Point(1, 2, 0));
  CHECK(contains(box2, Point(1, 2, 0)));   // corner
  CHECK(contains(box2, Point(0.5, 1, 7)));  // z ignored in 2D
  CHECK_FALSE(contains(box2, Point(1.0000001, 1, 0)));
  const Shape disc = Shape::sphere(2, Point(0, 0, 0), 1.0);
  CHECK(contains(disc, Point(1, 0, 0)));
  CHECK(contains(disc, Point(0.6, 0.8, 100)));
  const Shape ball = Shape::sphere(3, Point(0, 0, 0), 1.0);
  CHECK_FALSE(contains(ball, Point(0.6, 0.8, 0.1)));
  const Shape cyl = Shape::cylinder(V2(1, 1), 0.5, 0.0, 2.0);
  CHECK(contains(cyl, Point(1.5, 1, 2)));
  CHECK_FALSE(contains(cyl, Point(1, 1, 2.01)));
  CHECK_FALSE(contains(cyl, Point(1.4, 1.4, 1)));
  const Shape tri = Shape::polygon({V2(0, 0), V2(1, 0), V2(0, 1)});
  CHECK(contains(tri, Point(0.5, 0.5, 0)));
  CHECK_FALSE(contains(tri, Point(0.6, 0.5, 0)));
  const Shape prism = Shape::prism({V2(0, 0), V2(1, 0), V2(0, 1)}, 1.0, 2.0);
  CHECK(contains(prism, Point(0.2, 0.2, 1.5)));
  CHECK_FALSE(contains(prism, Point(0.2, 0.2, 0.5)));
}

TEST_CASE("bounding boxes and centres", "[geometry]") {
  const Shape cyl = Shape::cylinder(V2(1, 2), 0.5, -1.0, 3.0);
  const auto b = bounding_box(cyl);
  CHECK(b.min == Point(0.5, 1.5, -1));
  CHECK(b.max == Point(1.5, 2.5, 3));
  CHECK(centre(cyl) == Point(1, 2, 1));
  const Shape tri = Shape::polygon({V2(0, 0), V2(3, 0), V2(0, 3)});
  CHECK(centre(tri).x() == Approx(1.0));
  CHECK(centre(tri).y() == Approx(1.0));
  CHECK(bounding_box(Shape::sphere(2, Point(1, 1, 0), 1)).max == Point(2, 2, 0));
  CHECK(centre(Shape::box(3, Point(0, 0, 0), Point(2, 4, 6))) == Point(1, 2, 3));
}

TEST_CASE("segment interval: hand cases", "[geometry]") {
  const Shape box = Shape::box(2, Point(1, 1, 0), Point(2, 2, 0));
  auto iv = segment_interval(box, Point(0, 1.5, 0), Point(3, 1.5, 0));
  REQUIRE(iv);
  CHECK(iv->t0 == Approx(1.0 / 3));
  CHECK(iv->t1 == Approx(2.0 / 3));
  CHECK_FALSE(segment_interval(box, Point(0, 0, 0), Point(0.9, 0.9, 0)));
  iv = segment_interval(box, Point(1.5, 1.5, 0), Point(1.6, 1.6, 0));  // fully inside
  REQUIRE(iv);
  CHECK(iv->t0 == 0.0);
  CHECK(iv->t1 == 1.0);
  iv = segment_interval(box, Point(0, 2, 0), Point(3, 2, 0));  // along an edge: closed set
  REQUIRE(iv);
  CHECK(iv->t1 - iv->t0 == Approx(1.0 / 3));
  iv = segment_interval(Shape::sphere(2, Point(0, 0, 0), 1), Point(-2, 1, 0), Point(2, 1, 0));  // tangent
  REQUIRE(iv);
  CHECK(iv->t0 == Approx(0.5));
  CHECK(iv->t1 == Approx(0.5));
  CHECK_FALSE(segment_interval(Shape::sphere(2, Point(0, 0, 0), 1), Point(5, 5, 0), Point(5, 5, 0)));
  iv = segment_interval(Shape::sphere(2, Point(0, 0, 0), 1), Point(0.1, 0, 0), Point(0.1, 0, 0));
  REQUIRE(iv);
  CHECK(iv->t1 == 1.0);
}

namespace {

// Random shapes inside [0, 10]^d of every kind the dimension allows.
Shape random_shape(std::mt19937& rng, int dim) {
  std::uniform_real_distribution<double> u(0.0, 10.0), s(0.3, 3.0);
  const int kinds = dim == 2 ? 3 : 4;  // 2D: box, disc, polygon; 3D: + cylinder
  const int k = std::uniform_int_distribution<int>(0, kinds - 1)(rng);
  const Point c(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
  if (k == 0) {
    const Point h(s(rng), s(rng), s(rng));
    return Shape::box(dim, c - h, c + h);
  }
  if (k == 1) return Shape::sphere(dim, c, s(rng));
  if (k == 2) {
    // Convex polygon: sorted random angles on an ellipse.
    const int n = std::uniform_int_distribution<int>(3, 7)(rng);
    std::vector<double> ang;
    for (int i = 0; i < n; ++i) ang.push_back(std::uniform_real_distribution<double>(0, 2 * M_PI)(rng));
    std::sort(ang.begin(), ang.end());
    const double rx = s(rng), ry = s(rng);
    std::vector<V2> v;
    for (double a : ang) v.emplace_back(c.x() + rx * std::cos(a), c.y() + ry * std::sin(a));
    try {
      return dim == 2 ? Shape::polygon(v) : Shape::prism(v, c.z() - s(rng), c.z() + s(rng));
    } catch (const std::invalid_argument&) {
      return Shape::sphere(dim, c, 1.0);  // degenerate draw (near-collinear angles)
    }
  }
  return Shape::cylinder(V2(c.x(), c.y()), s(rng), c.z() - s(rng), c.z() + s(rng));
}

}  // namespace

TEST_CASE("segment interval agrees with dense point sampling", "[geometry]") {
  const int dim = GENERATE(2, 3);
  std::mt19937 rng(1234 + dim);
  std::uniform_real_distribution<double> u(-1.0, 11.0);
  const int samples = 2000;
  int inside_segments = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Shape sh = random_shape(rng, dim);
    const Point a(u(rng), u(rng), dim == 3 ? u(rng) : 0.0), b(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
    const auto iv = segment_interval(sh, a, b);
    const double tol = 1e-9;
    for (int i = 0; i <= samples; ++i) {
      const double t = double(i) / samples;
      const bool in = contains(sh, a + t * (b - a));
      if (iv && t > iv->t0 + tol && t < iv->t1 - tol) {
        CHECK(in);
      } else if (!iv || t < iv->t0 - tol || t > iv->t1 + tol) {
        CHECK_FALSE(in);
      }
    }
    if (iv) {
      ++inside_segments;
      CHECK(iv->t0 >= 0.0);
      CHECK(iv->t1 <= 1.0);
      CHECK(iv->t0 <= iv->t1);
    }
  }
  CHECK(inside_segments > 20);  // the test exercised both outcomes
}
