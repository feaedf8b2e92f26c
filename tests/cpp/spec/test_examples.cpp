// The shipped examples: every file loads, its task only uses defined APs, it round-trips
// through JSON, and the (in)feasibility it claims holds geometrically: the goals the task
// needs are reachable from the start on a collision-checked grid, except the sealed ones.
#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/geometry/labels.hpp"
#include "mvltl/spec/spec.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <queue>
#include <regex>
#include <set>

namespace fs = std::filesystem;
using mvltl::geometry::FclCollisionChecker;
using mvltl::geometry::Labeler;
using mvltl::geometry::Point;
using mvltl::spec::Spec;

namespace {

fs::path examples_dir() { return fs::path(__FILE__).parent_path().parent_path().parent_path().parent_path() / "examples"; }

// The identifiers of a formula that are not Boolean constants (a test-only AP scanner).
std::vector<std::string> formula_aps(const std::string& f) {
  static const std::regex ident("[a-z_][A-Za-z0-9_]*");
  std::vector<std::string> out;
  for (auto it = std::sregex_iterator(f.begin(), f.end(), ident); it != std::sregex_iterator(); ++it) {
    const std::string s = it->str();
    if (s != "true" && s != "false" && std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  }
  return out;
}

// The APs whose regions a grid search from the start reaches (every grid edge is checked
// with segment_free, so "reached" is a proof of reachability; "not reached" is evidence).
std::set<std::string> reachable_labels(const Spec& spec, double h) {
  const auto& ws = spec.workspace;
  const FclCollisionChecker checker(ws);
  const Labeler labeler(ws, ws.ap_names());
  const int d = ws.dimension;
  int n[3] = {1, 1, 1};
  for (int i = 0; i < d; ++i) n[i] = static_cast<int>(std::floor((ws.bounds.max[i] - ws.bounds.min[i]) / h)) + 1;
  auto pos = [&](int x, int y, int z) { return Point(ws.bounds.min.x() + x * h, ws.bounds.min.y() + y * h, d == 3 ? ws.bounds.min.z() + z * h : 0.0); };
  auto id = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * n[1] + y) * n[0] + x; };
  std::vector<char> seen(static_cast<std::size_t>(n[0]) * n[1] * n[2], 0);
  std::queue<std::array<int, 3>> q;
  std::uint64_t mask = labeler.mask(spec.start);
  for (int x = 0; x < n[0]; ++x)
    for (int y = 0; y < n[1]; ++y)
      for (int z = 0; z < n[2]; ++z)
        if ((pos(x, y, z) - spec.start).norm() <= 1.8 * h && checker.segment_free(spec.start, pos(x, y, z))) {
          seen[id(x, y, z)] = 1;
          q.push({x, y, z});
        }
  while (!q.empty()) {
    const auto [x, y, z] = q.front();
    q.pop();
    const Point p = pos(x, y, z);
    mask |= labeler.mask(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = (d == 3 ? -1 : 0); dz <= (d == 3 ? 1 : 0); ++dz) {
          const int a = x + dx, b = y + dy, c = z + dz;
          if (a < 0 || b < 0 || c < 0 || a >= n[0] || b >= n[1] || c >= n[2] || seen[id(a, b, c)]) continue;
          if (!checker.segment_free(p, pos(a, b, c))) continue;
          seen[id(a, b, c)] = 1;
          q.push({a, b, c});
        }
  }
  const auto names = labeler.names(mask);
  return {names.begin(), names.end()};
}

std::set<std::string> goals_of(const Spec& s) {
  std::set<std::string> g;
  for (const auto& r : s.workspace.regions) g.insert(r.name);
  return g;
}

}  // namespace

TEST_CASE("every example loads / uses only defined APs and round-trips", "[spec]") {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(examples_dir())) {
    if (entry.path().extension() != ".yaml" && entry.path().extension() != ".json") continue;
    ++count;
    INFO(entry.path());
    const Spec s = mvltl::spec::load_spec(entry.path().string());
    CHECK_NOTHROW(mvltl::spec::check_task_aps(s, formula_aps(s.task)));
    CHECK(mvltl::spec::parse_spec(mvltl::spec::spec_to_json(s)) == s);
    CHECK(FclCollisionChecker(s.workspace).point_free(s.start));
  }
  CHECK(count >= 6);
}

TEST_CASE("examples: sealed goals are unreachable / all others reachable", "[spec]") {
  struct Row {
    const char* file;
    std::set<std::string> sealed;
    double h;
  };
  const std::vector<Row> rows = {
      {"car_phi1.yaml", {"g2"}, 0.1},
      {"car_phi1_feasible.yaml", {}, 0.1},
      {"car_phi2.yaml", {"g2"}, 0.1},
      {"car_phi3.yaml", {"g4", "g9"}, 0.1},
      {"drone_phi1.yaml", {"g2"}, 0.25},
      {"drone_phi2.yaml", {"g2"}, 0.25},
      {"unit_square.yaml", {}, 0.02},
      {"floor_plan.yaml", {"store"}, 0.05},  // an occupancy grid map; the store's door is 0.3 m
  };
  for (const auto& row : rows) {
    INFO(row.file);
    const Spec s = mvltl::spec::load_spec((examples_dir() / row.file).string());
    const std::set<std::string> reached = reachable_labels(s, row.h);
    CHECK(reached.count(s.workspace.obstacle_label) == 0);
    for (const auto& g : goals_of(s)) {
      INFO("region " << g);
      CHECK(reached.count(g) == (row.sealed.count(g) ? 0u : 1u));
    }
  }
}
