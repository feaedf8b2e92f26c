// Labelling L_X and label traces: hand cases (overlaps, tangents, boundaries) and a
// property test against point labels sampled densely along random segments.
#include "mvltl/geometry/labels.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <stdexcept>

using mvltl::geometry::label_mask;
using mvltl::geometry::label_of;
using mvltl::geometry::label_trace;
using mvltl::geometry::Labeler;
using mvltl::geometry::LabelTrace;
using mvltl::geometry::Point;
using mvltl::geometry::Region;
using mvltl::geometry::Shape;
using mvltl::geometry::Workspace;
using V2 = Eigen::Vector2d;

namespace {

// g1 = [1,3]x[1,3], g2 = disc((3,2), 1) overlapping g1, g3 = triangle, one obstacle box.
Workspace overlapping() {
  Workspace ws;
  ws.dimension = 2;
  ws.bounds.max = Point(10, 10, 0);
  ws.regions.push_back(Region{"g1", Shape::box(2, Point(1, 1, 0), Point(3, 3, 0))});
  ws.regions.push_back(Region{"g2", Shape::sphere(2, Point(3, 2, 0), 1.0)});
  ws.regions.push_back(Region{"g3", Shape::polygon({V2(6, 6), V2(8, 6), V2(6, 8)})});
  ws.obstacles.push_back(Shape::box(2, Point(7, 1, 0), Point(8, 2, 0)));
  return ws;
}

void check_invariants(const LabelTrace& tr, std::uint64_t ma, std::uint64_t mb) {
  REQUIRE_FALSE(tr.empty());
  CHECK(tr.front().t_begin == 0.0);
  CHECK(tr.back().t_end == 1.0);
  CHECK(tr.front().mask == ma);
  CHECK(tr.back().mask == mb);
  for (std::size_t i = 0; i < tr.size(); ++i) {
    CHECK(tr[i].t_begin <= tr[i].t_end);
    if (i > 0) {
      CHECK(tr[i].t_begin == tr[i - 1].t_end);
      CHECK(tr[i].mask != tr[i - 1].mask);
    }
  }
}

}  // namespace

TEST_CASE("label_of: overlapping regions and the obstacle label", "[geometry]") {
  const Workspace ws = overlapping();
  CHECK(label_of(ws, Point(0.5, 0.5, 0)).empty());
  CHECK(label_of(ws, Point(1.5, 1.5, 0)) == std::vector<std::string>{"g1"});
  CHECK(label_of(ws, Point(2.5, 2, 0)) == std::vector<std::string>{"g1", "g2"});
  CHECK(label_of(ws, Point(3.5, 2, 0)) == std::vector<std::string>{"g2"});
  CHECK(label_of(ws, Point(3, 3, 0)) == std::vector<std::string>{"g1", "g2"});  // closed sets
  CHECK(label_of(ws, Point(7.5, 1.5, 0)) == std::vector<std::string>{"o"});
  CHECK(label_of(ws, Point(6.5, 6.5, 0)) == std::vector<std::string>{"g3"});
}

TEST_CASE("label_mask follows the caller's AP order", "[geometry]") {
  const Workspace ws = overlapping();
  const std::vector<std::string> aps{"o", "g2", "zz", "g1"};
  CHECK(label_mask(ws, Point(2.5, 2, 0), aps) == 0b1010);
  CHECK(label_mask(ws, Point(7.5, 1.5, 0), aps) == 0b0001);
  CHECK(label_mask(ws, Point(6.5, 6.5, 0), aps) == 0);  // g3 not among the APs
  const Labeler lab(ws, aps);
  CHECK(lab.names(0b1011) == std::vector<std::string>{"o", "g2", "g1"});
  CHECK_THROWS_AS(Labeler(ws, {"g1", "g1"}), std::invalid_argument);
  std::vector<std::string> many;
  for (int i = 0; i < 65; ++i) many.push_back("p" + std::to_string(i));
  CHECK_THROWS_AS(Labeler(ws, many), std::invalid_argument);
}

TEST_CASE("label trace through overlapping regions", "[geometry]") {
  const Workspace ws = overlapping();
  const std::vector<std::string> aps{"g1", "g2", "g3", "o"};
  // y = 2 from x = 0 to x = 5: {} [0,1) g1 [1,2) g1g2 [2,3] g2 (3,4] {} (4,5].
  const LabelTrace tr = label_trace(ws, Point(0, 2, 0), Point(5, 2, 0), aps);
  REQUIRE(tr.size() == 5);
  const std::uint64_t masks[] = {0b00, 0b01, 0b11, 0b10, 0b00};
  const double starts[] = {0.0, 0.2, 0.4, 0.6, 0.8};
  for (int i = 0; i < 5; ++i) {
    CHECK(tr[i].mask == masks[i]);
    CHECK(tr[i].t_begin == Approx(starts[i]).margin(1e-12));
  }
  check_invariants(tr, 0, 0);
}

TEST_CASE("label trace: instants / boundaries / end points", "[geometry]") {
  const Workspace ws = overlapping();
  const Labeler lab(ws, {"g1", "g2", "g3", "o"});
  // Tangent to g2's circle at (3, 3)... which is also g1's corner; use the bottom: y = 1
  // touches the disc at (3, 1) and runs along g1's bottom edge (a closed set).
  {
    const LabelTrace tr = lab.trace(Point(4, 0, 0), Point(4, 4, 0));  // x = 4 is tangent to g2
    REQUIRE(tr.size() == 1);
    CHECK(tr[0].mask == 0);
    const LabelTrace with = lab.trace(Point(4, 0, 0), Point(4, 4, 0), true);
    REQUIRE(with.size() == 3);
    CHECK(with[1].mask == 0b10);
    CHECK(with[1].t_begin == with[1].t_end);
    CHECK(with[1].t_begin == Approx(0.5));
    check_invariants(with, 0, 0);
  }
  {
    // Starts on g1's boundary and leaves at once: the first span is the instant {g1}.
    const LabelTrace tr = lab.trace(Point(1, 1.5, 0), Point(0, 1.5, 0));
    REQUIRE(tr.size() == 2);
    CHECK(tr[0].mask == 0b01);
    CHECK(tr[0].t_end == 0.0);
    CHECK(tr[1].mask == 0);
    check_invariants(tr, 0b01, 0);
  }
  {
    // Ends inside g3 after crossing the obstacle label nowhere; zero-length segment.
    const LabelTrace tr = lab.trace(Point(6.5, 6.5, 0), Point(6.5, 6.5, 0));
    REQUIRE(tr.size() == 1);
    CHECK(tr[0].mask == 0b100);
    CHECK(tr[0].t_end == 1.0);
  }
  {
    // Through the obstacle: the obstacle label appears like a region.
    const LabelTrace tr = lab.trace(Point(6, 1.5, 0), Point(9, 1.5, 0));
    REQUIRE(tr.size() == 3);
    CHECK(tr[1].mask == 0b1000);
    CHECK(tr[1].t_begin == Approx(1.0 / 3));
    CHECK(tr[1].t_end == Approx(2.0 / 3));
  }
}

TEST_CASE("adjacent regions: the shared boundary point is an instant", "[geometry]") {
  Workspace ws;
  ws.dimension = 2;
  ws.bounds.max = Point(4, 4, 0);
  ws.regions.push_back(Region{"a", Shape::box(2, Point(0, 0, 0), Point(1, 4, 0))});
  ws.regions.push_back(Region{"b", Shape::box(2, Point(1, 0, 0), Point(2, 4, 0))});
  const Labeler lab(ws, {"a", "b"});
  const LabelTrace tr = lab.trace(Point(0.5, 1, 0), Point(1.5, 1, 0));
  REQUIRE(tr.size() == 2);
  CHECK(tr[0].mask == 0b01);
  CHECK(tr[1].mask == 0b10);
  CHECK(tr[1].t_begin == Approx(0.5));
  const LabelTrace with = lab.trace(Point(0.5, 1, 0), Point(1.5, 1, 0), true);
  REQUIRE(with.size() == 3);
  CHECK(with[1].mask == 0b11);
}

TEST_CASE("label trace matches dense point labels on random segments", "[geometry]") {
  const int dim = GENERATE(2, 3);
  std::mt19937 rng(99 + dim);
  std::uniform_real_distribution<double> u(0.0, 10.0), s(0.5, 2.5);
  Workspace ws;
  ws.dimension = dim;
  ws.bounds.max = dim == 2 ? Point(10, 10, 0) : Point(10, 10, 10);
  std::vector<std::string> aps;
  for (int i = 0; i < 12; ++i) {
    const Point c(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
    const std::string name = "g" + std::to_string(i);
    aps.push_back(name);
    if (i % 3 == 0) {
      ws.regions.push_back(Region{name, Shape::sphere(dim, c, s(rng))});
    } else if (i % 3 == 1) {
      const Point h(s(rng), s(rng), s(rng));
      ws.regions.push_back(Region{name, Shape::box(dim, c - h, c + h)});
    } else {
      std::vector<V2> v{V2(c.x(), c.y()), V2(c.x() + s(rng), c.y()), V2(c.x(), c.y() + s(rng))};
      ws.regions.push_back(Region{name, dim == 2 ? Shape::polygon(v) : Shape::prism(v, c.z() - 1, c.z() + 1)});
    }
  }
  aps.push_back("o");
  ws.obstacles.push_back(Shape::sphere(dim, Point(5, 5, dim == 3 ? 5 : 0), 1.0));
  const Labeler lab(ws, aps);
  int multi = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Point a(u(rng), u(rng), dim == 3 ? u(rng) : 0.0), b(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
    const LabelTrace tr = lab.trace(a, b);
    check_invariants(tr, lab.mask(a), lab.mask(b));
    multi += tr.size() > 2;
    std::size_t k = 0;
    const int n = 3000;
    for (int i = 1; i < n; ++i) {
      const double t = double(i) / n;
      while (k + 1 < tr.size() && tr[k].t_end < t) ++k;
      // Skip samples within rounding distance of a breakpoint.
      if (std::abs(t - tr[k].t_begin) < 1e-9 || std::abs(t - tr[k].t_end) < 1e-9) continue;
      INFO("trial " << trial << " t " << t);
      CHECK(lab.mask(a + t * (b - a)) == tr[k].mask);
    }
  }
  CHECK(multi > 50);
}

TEST_CASE("BoxTree finds exactly the boxes a brute-force scan finds", "[labels][box_tree]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10.0), w(0.0, 0.6);
  for (int dim : {2, 3}) {
    std::vector<mvltl::geometry::Aabb> boxes;
    for (int i = 0; i < 3000; ++i) {
      Point lo(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
      Point hi = lo + Point(w(rng), w(rng), dim == 3 ? w(rng) : 0.0);
      boxes.push_back({lo, hi});
    }
    boxes.push_back({Point(2, 2, 0), Point(2, 2, 0)});  // a degenerate box (a point)
    const mvltl::geometry::BoxTree tree(boxes, dim);
    for (int q = 0; q < 500; ++q) {
      Point lo(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
      const Point hi = lo + (q % 2 ? Point(w(rng), w(rng), dim == 3 ? w(rng) : 0.0) : Point::Zero());
      std::vector<std::size_t> found, expected;
      tree.overlapping({lo, hi}, [&](std::size_t k) { found.push_back(k); });
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        bool hit = true;
        for (int i = 0; i < dim; ++i) hit = hit && !(hi[i] < boxes[k].min[i] || lo[i] > boxes[k].max[i]);
        if (hit) expected.push_back(k);
      }
      std::sort(found.begin(), found.end());
      CHECK(found == expected);
    }
  }
}

TEST_CASE("labels of a world with many obstacles are the same through the index", "[labels][box_tree]") {
  // More than Labeler::kIndexFrom shapes: the index answers; a brute-force label_of checks it.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  Workspace ws;
  ws.dimension = 2;
  ws.bounds.min = Point(0, 0, 0);
  ws.bounds.max = Point(20, 20, 0);
  for (int i = 0; i < 400; ++i) ws.obstacles.push_back(Shape::sphere(2, Point(u(rng), u(rng), 0), 0.3));
  for (int i = 0; i < 40; ++i)
    ws.regions.push_back({"r" + std::to_string(i % 5), Shape::sphere(2, Point(u(rng), u(rng), 0), 0.8)});
  std::vector<std::string> aps{"o", "r0", "r1", "r2", "r3", "r4"};
  const Labeler labeler(ws, aps);
  for (int q = 0; q < 2000; ++q) {
    const Point p(u(rng), u(rng), 0);
    std::uint64_t expected = 0;
    for (const auto& name : label_of(ws, p))
      expected |= std::uint64_t{1} << (std::find(aps.begin(), aps.end(), name) - aps.begin());
    CHECK(labeler.mask(p) == expected);
    const Point b(u(rng), u(rng), 0);
    const LabelTrace t = labeler.trace(p, b);
    CHECK(t.front().mask == labeler.mask(p));
    CHECK(t.back().mask == labeler.mask(b));
  }
}
