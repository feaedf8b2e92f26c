// The cell decomposition at scale: the index-driven classification on worlds of many
// obstacles (every cell's status and labels re-checked at sampled points), touching pairs
// exactly the leaves that touch, and refine_passages (the lower bound's decomposition refined
// for the witness) equal to a decomposition built with passages resolved, cell for cell, with
// the same lower bound.
#include "mvltl/planning/free_space.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <set>

#include "mvltl/automata/reduce.hpp"
#include "mvltl/automata/translate.hpp"
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/geometry/labels.hpp"
#include "mvltl/ltl/parser.hpp"
#include "mvltl/planning/certificate.hpp"

using mvltl::geometry::Point;
using mvltl::geometry::Shape;
using mvltl::geometry::Workspace;
using namespace mvltl::planning;

namespace {

// `count` obstacles of every kind scattered over a square (cube) of side `side`, goal g near
// the far corner, region r in the middle; the start corner (1, 1) kept clear.
Workspace random_world(int dim, int count, double side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> at(0, side), size(0.1, 0.7);
  Workspace ws;
  ws.dimension = dim;
  ws.bounds.max = Point(side, side, dim == 3 ? side / 2 : 0);
  ws.robot_radius = 0.15;
  while (static_cast<int>(ws.obstacles.size()) < count) {
    const Point c(at(rng), at(rng), dim == 3 ? at(rng) / 2 : 0);
    if ((c - Point(1, 1, dim == 3 ? 1 : 0)).norm() < 1.2) continue;
    const double a = size(rng), b = size(rng);
    switch (ws.obstacles.size() % 4) {
      case 0: ws.obstacles.push_back(Shape::box(dim, c, c + Point(a, b, dim == 3 ? a : 0))); break;
      case 1: ws.obstacles.push_back(Shape::sphere(dim, c, a / 2)); break;
      case 2:
        if (dim == 2) ws.obstacles.push_back(Shape::polygon({{c.x(), c.y()}, {c.x() + a, c.y()}, {c.x(), c.y() + b}}));
        else ws.obstacles.push_back(Shape::cylinder({c.x(), c.y()}, a / 2, c.z(), c.z() + b));
        break;
      default:  // a thin wall: passages between walls
        ws.obstacles.push_back(Shape::box(dim, c, c + Point(0.05, 2 * b, dim == 3 ? b : 0)));
    }
  }
  const Point z(0, 0, dim == 3 ? side / 4 : 0);
  ws.regions.push_back({"g", Shape::sphere(dim, Point(side - 1, side - 1, 0) + z, 0.5)});
  ws.regions.push_back({"r", Shape::box(dim, Point(side / 2 - 1, side / 2 - 1, 0), Point(side / 2 + 1, side / 2, dim == 3 ? side / 2 : 0))});
  return ws;
}

bool same_cells(const FreeSpace& a, const FreeSpace& b) {
  if (a.cells().size() != b.cells().size() || a.touching() != b.touching()) return false;
  for (std::size_t i = 0; i < a.cells().size(); ++i) {
    const Cell& x = a.cells()[i];
    const Cell& y = b.cells()[i];
    for (int k = 0; k < 3; ++k)
      if (x.lo[k] != y.lo[k] || x.hi[k] != y.hi[k]) return false;
    if (x.status != y.status || x.label_in != y.label_in || x.label_mixed != y.label_mixed) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("free space: refine_passages gives the decomposition built with passages resolved", "[certificate][free_space]") {
  const auto nba = mvltl::automata::to_state_based(mvltl::automata::translate(mvltl::ltl::parse("G !o & F g & G F r")));
  const RelaxedProduct product(nba, true);
  std::size_t refined = 0;  // worlds where the passages split cells further
  for (int dim : {2, 3})
    for (unsigned seed : {1u, 2u, 3u}) {
      INFO("dimension " << dim << ", seed " << seed);
      const Workspace ws = random_world(dim, dim == 2 ? 300 : 120, dim == 2 ? 24 : 10, seed);
      const mvltl::geometry::Labeler labeler(ws, nba.aps());
      FreeSpaceOptions coarse;
      coarse.resolve_passages = false;
      if (dim == 3) coarse.resolution = 0.05;
      FreeSpace lazy(ws, nba.aps(), coarse);
      const std::size_t coarse_cells = lazy.cells().size();
      const Point start(1, 1, dim == 3 ? 1 : 0);
      const ViolationBound before = violation_lower_bound(lazy, product, labeler, start);
      CHECK_FALSE(lazy.resolves_passages());
      lazy.refine_passages();
      CHECK(lazy.resolves_passages());
      FreeSpaceOptions fine = coarse;
      fine.resolve_passages = true;
      const FreeSpace eager(ws, nba.aps(), fine);
      CHECK(eager.cells().size() > 1000);
      CHECK(same_cells(lazy, eager));
      refined += eager.cells().size() > coarse_cells;
      const ViolationBound after = violation_lower_bound(lazy, product, labeler, start);
      const ViolationBound direct = violation_lower_bound(eager, product, labeler, start);
      REQUIRE(before.computed);
      CHECK(after.violation == direct.violation);
      CHECK(after.zones == direct.zones);
      // A refinement only tightens: its bound is at least the coarse one's.
      CHECK(after.violation.value_or(1 << 20) >= before.violation.value_or(1 << 20));
      lazy.refine_passages();  // a second time: nothing changes
      CHECK(same_cells(lazy, eager));
    }
  CHECK(refined >= 4);
}

TEST_CASE("free space: many obstacles: cells sound at sampled points, touching pairs exact", "[certificate][free_space]") {
  const Workspace ws = random_world(2, 600, 30, 7);
  const std::vector<std::string> aps{"g", "r", "o"};
  const mvltl::geometry::Labeler labeler(ws, aps);
  const mvltl::geometry::FclCollisionChecker checker(ws);
  for (bool passages : {false, true}) {
    FreeSpaceOptions o;
    o.resolve_passages = passages;
    const FreeSpace space(ws, aps, o);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    std::size_t counts[3] = {0, 0, 0};
    for (std::size_t i = 0; i < space.cells().size(); i += 5) {
      const Cell& c = space.cells()[i];
      ++counts[static_cast<int>(c.status)];
      const Point lo = space.point(c.lo), hi = space.point(c.hi);
      for (int n = 0; n < 3; ++n) {
        Point p = Point::Zero();
        for (int k = 0; k < 2; ++k) p[k] = lo[k] + u(rng) * (hi[k] - lo[k]);
        if (c.status == CellStatus::blocked) CHECK_FALSE(checker.point_free(p));
        if (c.status == CellStatus::free) CHECK(checker.point_free(p));
        if (c.status != CellStatus::blocked && checker.point_free(p)) CHECK((labeler.mask(p) & ~c.label_mixed) == c.label_in);
      }
    }
    CHECK(counts[0] > 100);
    CHECK(counts[1] > 100);
    // Touching: sorted, unique, both passable, closed boxes meeting; and every touching pair
    // of a sample of cells is listed.
    const auto& cells = space.cells();
    const auto& touching = space.touching();
    CHECK(std::is_sorted(touching.begin(), touching.end()));
    CHECK(std::adjacent_find(touching.begin(), touching.end()) == touching.end());
    auto touch = [&](int i, int j) {
      for (int k = 0; k < 2; ++k)
        if (cells[i].lo[k] > cells[j].hi[k] || cells[j].lo[k] > cells[i].hi[k]) return false;
      return true;
    };
    for (const auto& [i, j] : touching) {
      REQUIRE(i < j);
      REQUIRE(touch(i, j));
      REQUIRE(cells[i].status != CellStatus::blocked);
      REQUIRE(cells[j].status != CellStatus::blocked);
    }
    const std::set<std::pair<int, int>> listed(touching.begin(), touching.end());
    std::size_t checked = 0;
    for (int i = 0; i < static_cast<int>(cells.size()); i += 97)
      for (int j = i + 1; j < static_cast<int>(cells.size()); j += 13) {
        if (cells[i].status == CellStatus::blocked || cells[j].status == CellStatus::blocked) continue;
        CHECK(listed.count({i, j}) == (touch(i, j) ? 1u : 0u));
        ++checked;
      }
    CHECK(checked > 10000);
  }
}

TEST_CASE("witness on a refined decomposition: a valid plan at the bound", "[certificate][free_space]") {
  const auto nba = mvltl::automata::to_state_based(mvltl::automata::translate(mvltl::ltl::parse("G !o & F g")));
  const RelaxedProduct product(nba, true);
  const Workspace ws = random_world(2, 300, 24, 11);
  const mvltl::geometry::Labeler labeler(ws, nba.aps());
  const mvltl::geometry::FclCollisionChecker checker(ws);
  const Point start(1, 1, 0);
  FreeSpaceOptions coarse;
  coarse.resolve_passages = false;
  FreeSpace space(ws, nba.aps(), coarse);
  const ViolationBound lb = violation_lower_bound(space, product, labeler, start);
  REQUIRE(lb.computed);
  space.refine_passages();
  const ViolationBound fine = violation_lower_bound(space, product, labeler, start);
  const WitnessPath w = witness_lasso(space, product, labeler, checker, start, 0.5, Objective(std::nullopt), 1.0, fine);
  REQUIRE(w.found());
  CHECK(w.cost.violation == *lb.violation);
  int violation = 0;
  for (const auto* path : {&w.prefix, &w.suffix}) {
    if (path->size() == 1) violation += product.violation((*path)[0].label, (*path)[0].q, (*path)[0].q);
    for (std::size_t i = 0; i + 1 < path->size(); ++i) {
      const auto& a = (*path)[i];
      const auto& b = (*path)[i + 1];
      REQUIRE(checker.segment_free(a.x, b.x));
      REQUIRE((b.x - a.x).norm() <= 0.5 + 1e-9);
      CHECK(a.label == labeler.mask(a.x));
      std::vector<std::uint64_t> trace;
      for (const auto& span : labeler.trace(a.x, b.x)) trace.push_back(span.mask);
      const auto v = product.edge_violation(trace, a.q, b.q);
      REQUIRE(v);
      violation += *v;
    }
  }
  CHECK(violation == w.cost.violation);
  CHECK(w.prefix.front().x == start);
  CHECK(w.prefix.back().x == w.suffix.front().x);
}
