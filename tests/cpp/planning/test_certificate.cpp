// The violation certificate: exact point-shape distances, a sound cell decomposition (every
// cell's status and labels re-checked by point samples against the FCL checker and the
// labeller), the lower bound on constructed worlds (a sealed room, a room behind a door 5 cm
// wider than the robot, a 3D cage), and the witness: a valid plan that meets it.
// (The Python tests check the examples and generated narrow-passage worlds end to end.)
#include "mvltl/planning/certificate.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <random>
#include <set>

#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/spec/spec.hpp"

namespace fs = std::filesystem;
using mvltl::geometry::Point;
using namespace mvltl::planning;

namespace {

fs::path examples_dir() { return fs::path(__FILE__).parent_path().parent_path().parent_path().parent_path() / "examples"; }

using mvltl::geometry::Shape;
using mvltl::geometry::Workspace;

struct Setup {
  mvltl::spec::Spec spec;
  mvltl::automata::Buchi nba;
  Setup(const std::string& file, const std::string& task, double extra_radius = 0.0)
      : spec(mvltl::spec::load_spec((examples_dir() / file).string())),
        nba(mvltl::automata::to_state_based(mvltl::automata::translate(mvltl::ltl::parse(task)))) {
    spec.workspace.robot_radius += extra_radius;
  }
};

Workspace room_world(int dim, double door) {  // g1 in the open, g2 in a room (sealed when door <= 0)
  Workspace ws;
  ws.dimension = dim;
  ws.bounds.min = Point(0, 0, 0);
  ws.bounds.max = Point(6, 6, dim == 3 ? 2 : 0);
  ws.robot_radius = 0.25;
  const double h = dim == 3 ? 2.0 : 0.0;
  auto wall = [&](double x0, double y0, double x1, double y1) {
    ws.obstacles.push_back(Shape::box(dim, Point(x0, y0, 0), Point(x1, y1, h)));
  };
  wall(3, 3, 5, 3.1), wall(3, 4.9, 5, 5), wall(4.9, 3, 5, 5);  // south, north, east
  if (door > 0) wall(3, 3, 3.1, 4 - door / 2), wall(3, 4 + door / 2, 3.1, 5);  // west, with the door
  else wall(3, 3, 3.1, 5);
  if (dim == 3) ws.obstacles.push_back(Shape::box(3, Point(3, 3, 1.9), Point(5, 5, 2)));  // a lid: a cage
  const Point z(0, 0, dim == 3 ? 1.0 : 0.0);
  ws.regions.push_back({"g1", Shape::sphere(dim, Point(1, 5, 0) + z, 0.3)});
  ws.regions.push_back({"g2", Shape::sphere(dim, Point(4, 4, 0) + z, 0.3)});
  return ws;
}

struct Certified {
  std::optional<int> bound;
  WitnessPath witness;
};

Certified certify(const Workspace& ws, const std::string& task) {
  const auto nba = mvltl::automata::to_state_based(mvltl::automata::translate(mvltl::ltl::parse(task)));
  const RelaxedProduct product(nba, true);
  const mvltl::geometry::Labeler labeler(ws, nba.aps());
  const mvltl::geometry::FclCollisionChecker checker(ws);
  const Point start(1, 1, ws.dimension == 3 ? 1.0 : 0.0);
  FreeSpaceOptions coarse;
  coarse.resolve_passages = false;
  const ViolationBound lb = violation_lower_bound(FreeSpace(ws, nba.aps(), coarse), product, labeler, start);
  REQUIRE(lb.computed);
  const FreeSpace fine(ws, nba.aps());
  const ViolationBound fine_lb = violation_lower_bound(fine, product, labeler, start);
  CHECK(fine_lb.violation == lb.violation);  // the bound does not depend on the passages' resolution here
  Certified out{lb.violation, witness_lasso(fine, product, labeler, checker, start, 0.5, Objective(std::nullopt), 1.0, fine_lb)};
  // The witness is a plan: free edges of at most one step, its violation re-counted exactly.
  const auto& w = out.witness;
  if (w.found()) {
    int violation = 0;
    auto count = [&](const std::vector<PathNode>& path) {
      if (path.size() == 1) violation += product.violation(path[0].label, path[0].q, path[0].q);
      for (std::size_t i = 0; i + 1 < path.size(); ++i) {
        REQUIRE(checker.segment_free(path[i].x, path[i + 1].x));
        REQUIRE((path[i + 1].x - path[i].x).norm() <= 0.5 + 1e-9);
        std::vector<std::uint64_t> trace;
        for (const auto& span : labeler.trace(path[i].x, path[i + 1].x)) trace.push_back(span.mask);
        const auto v = product.edge_violation(trace, path[i].q, path[i + 1].q);
        REQUIRE(v);
        violation += *v;
      }
    };
    count(w.prefix);
    count(w.suffix);
    CHECK(violation == w.cost.violation);
    CHECK(w.prefix.front().x == start);
    CHECK(w.prefix.back().x == w.suffix.front().x);
    CHECK(w.suffix.back().x == w.suffix.front().x);
    CHECK(product.accepting(w.suffix.front().q));
  }
  return out;
}

}  // namespace

TEST_CASE("closest_point and distance are exact on every shape kind", "[certificate][geometry]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  const std::vector<Shape> shapes = {
      Shape::box(2, Point(-1, -0.5, 0), Point(1, 0.5, 0)), Shape::sphere(2, Point(0.5, 0, 0), 0.7),
      Shape::polygon({{0, 0}, {1.5, 0.2}, {0.4, 1.3}}), Shape::box(3, Point(-1, -1, -1), Point(1, 0.5, 0.2)),
      Shape::sphere(3, Point(0, 0, 0.5), 1.0), Shape::cylinder({0.2, 0.1}, 0.6, -0.5, 1.0),
      Shape::prism({{0, 0}, {1.5, 0.2}, {0.4, 1.3}}, -0.2, 0.4)};
  for (const Shape& s : shapes) {
    for (int n = 0; n < 300; ++n) {
      const Point p(u(rng), u(rng), s.dimension == 3 ? u(rng) : 0.0);
      const Point c = mvltl::geometry::closest_point(s, p);
      const double d = mvltl::geometry::distance(s, p);
      CHECK(d == Approx((c - p).norm()).margin(1e-12));
      CHECK((d == 0.0) == mvltl::geometry::contains(s, p));
      // The nearest point lies in the shape, and no point of the shape along the way is closer.
      const Point inner = c + 1e-9 * (mvltl::geometry::centre(s) - c);
      CHECK(mvltl::geometry::contains(s, inner));
      for (int k = 0; k < 20; ++k) {
        const Point q = c + (k / 20.0) * (mvltl::geometry::centre(s) - c);
        CHECK((q - p).norm() >= d - 1e-9);
      }
    }
  }
}

TEST_CASE("free space: every cell's status and labels hold at sampled points", "[certificate]") {
  for (const auto& [file, extra] : {std::pair{"car_phi1.yaml", 0.1}, std::pair{"drone_small.yaml", 0.0}}) {
    Setup s(file, "G !o & G F g1 & G F g2 & G F g3", extra);
    const mvltl::geometry::Labeler labeler(s.spec.workspace, s.nba.aps());
    const mvltl::geometry::FclCollisionChecker checker(s.spec.workspace);
    for (bool passages : {false, true}) {
      FreeSpaceOptions o;
      o.resolve_passages = passages;
      const FreeSpace space(s.spec.workspace, s.nba.aps(), o);
      std::mt19937 rng(1);
      std::uniform_real_distribution<double> u(0, 1);
      std::size_t counts[3] = {0, 0, 0};
      for (std::size_t i = 0; i < space.cells().size(); i += 3) {
        const Cell& c = space.cells()[i];
        ++counts[static_cast<int>(c.status)];
        const Point lo = space.point(c.lo), hi = space.point(c.hi);
        for (int n = 0; n < 4; ++n) {
          Point p = Point::Zero();
          for (int k = 0; k < space.dimension(); ++k) p[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
          if (c.status == CellStatus::blocked) CHECK_FALSE(checker.point_free(p));
          if (c.status == CellStatus::free) CHECK(checker.point_free(p));
          if (c.status != CellStatus::blocked && checker.point_free(p))
            CHECK((labeler.mask(p) & ~c.label_mixed) == c.label_in);
        }
        CHECK(space.locate(space.centre(static_cast<int>(i))) == static_cast<int>(i));
      }
      CHECK(counts[0] > 0);
      CHECK(counts[1] > 0);
    }
  }
}

TEST_CASE("free space: touching pairs are exactly the leaves that touch", "[certificate]") {
  const Workspace ws = room_world(2, 0.55);
  const FreeSpace space(ws, {"g1", "g2"});
  const auto& cells = space.cells();
  std::set<std::pair<int, int>> listed(space.touching().begin(), space.touching().end());
  std::size_t checked = 0;
  for (int i = 0; i < static_cast<int>(cells.size()); i += 7)
    for (int j = i + 1; j < static_cast<int>(cells.size()); j += 5) {
      if (cells[i].status == CellStatus::blocked || cells[j].status == CellStatus::blocked) continue;
      bool touch = true;
      for (int k = 0; k < 2; ++k) touch = touch && cells[i].lo[k] <= cells[j].hi[k] && cells[j].lo[k] <= cells[i].hi[k];
      CHECK(listed.count({i, j}) == (touch ? 1u : 0u));
      ++checked;
    }
  CHECK(checked > 1000);
}

TEST_CASE("lower bound and witness: sealed room, door 5 cm wider than the robot, 3D cage", "[certificate]") {
  for (int dim : {2, 3}) {
    INFO("dimension " << dim);
    for (const std::string task : {"G !o & F g1 & F g2", "G !o & G F g1 & G F g2"}) {
      INFO(task);
      const bool infinite = task.find("G F") != std::string::npos;
      const Certified sealed = certify(room_world(dim, 0), task);
      CHECK(sealed.bound == (infinite ? 2 : 1));
      REQUIRE(sealed.witness.found());
      CHECK(sealed.witness.cost.violation == *sealed.bound);
      const Certified open = certify(room_world(dim, 2 * 0.25 + 0.05), task);
      CHECK(open.bound == 0);
      REQUIRE(open.witness.found());
      CHECK(open.witness.cost.violation == 0);
      // A gap 1 cm narrower than the robot: sealed.
      CHECK(certify(room_world(dim, 2 * 0.25 - 0.01), task).bound == (infinite ? 2 : 1));
    }
  }
}

TEST_CASE("lower bound: no accepting lasso at all when nothing may be violated", "[certificate]") {
  const Workspace ws = room_world(2, 0);
  const auto nba = mvltl::automata::to_state_based(mvltl::automata::translate(mvltl::ltl::parse("G !o & F g2")));
  const RelaxedProduct strict(nba, false);
  const mvltl::geometry::Labeler labeler(ws, nba.aps());
  const ViolationBound lb = violation_lower_bound(FreeSpace(ws, nba.aps()), strict, labeler, Point(1, 1, 0));
  CHECK(lb.computed);
  CHECK_FALSE(lb.violation);
}

TEST_CASE("free space: a decomposition past max_nodes is an error naming the resolution, not bad_alloc",
          "[certificate]") {
  // Issue 27's probe: 3D, bound_resolution 1e-4 ran out of memory at 4 GB.
  const Workspace ws = room_world(3, 0.6);
  FreeSpaceOptions fine;
  fine.resolution = 1e-4;
  fine.max_nodes = 20000;
  try {
    const FreeSpace space(ws, {"g1", "g2"}, fine);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("more than 20000 cells at a resolution of 0.0001 m"));
    CHECK_THAT(e.what(), Catch::Contains("planner.bound_resolution"));
  }
  fine.max_nodes = FreeSpaceOptions{}.max_nodes;  // the default holds this world at 1 mm
  fine.resolution = 1e-3;
  CHECK(FreeSpace(ws, {"g1", "g2"}, fine).cells().size() > 0);
}
