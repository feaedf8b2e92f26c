// Spec loader: one table row per error class (inline YAML, Spot `degenid.test` style),
// then the accepted forms, JSON input, and the spec_to_json round trip.
#include "mvltl/spec/spec.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

using mvltl::geometry::Point;
using mvltl::geometry::ShapeKind;
using mvltl::spec::check_task_aps;
using mvltl::spec::load_spec;
using mvltl::spec::parse_spec;
using mvltl::spec::Spec;
using mvltl::spec::spec_to_json;
using mvltl::spec::SpecError;

namespace {

// A valid 2D spec; error rows are built by replacing one line (by its key) or appending.
const std::string kBase2D =
    "dimension: 2\n"
    "bounds: [[0, 10], [0, 10]]\n"
    "robot: {radius: 0.1}\n"
    "start: [0.5, 0.5]\n"
    "obstacles:\n"
    "  - {type: box, min: [2, 2], max: [3, 6]}\n"
    "  - {type: sphere, center: [7, 7], radius: 0.5}\n"
    "regions:\n"
    "  g1: {type: sphere, center: [1, 9], radius: 0.4}\n"
    "  g2: {type: box, min: [8, 1], max: [9, 2]}\n"
    "task: \"G !o & F (g1 & F g2)\"\n";

const std::string kBase3D =
    "dimension: 3\n"
    "bounds: [[0, 10], [0, 10], [0, 4]]\n"
    "robot: {radius: 0.2}\n"
    "start: [0.5, 0.5, 1]\n"
    "obstacles:\n"
    "  - {type: cylinder, center: [5, 5], radius: 0.4, height: [0, 3]}\n"
    "  - {type: polygon, vertices: [[1, 1], [2, 1], [1, 2]], height: [0, 2]}\n"
    "regions:\n"
    "  g1: {type: sphere, center: [1, 9, 2], radius: 0.4}\n"
    "task: \"G !o & F g1\"\n";

// kBase2D with the line starting with `key:` replaced by `line` (or appended when absent;
// removed when `line` is empty).
std::string with(const std::string& key, const std::string& line, const std::string& base = kBase2D) {
  std::string out, cur;
  bool done = false;
  std::size_t pos = 0;
  while (pos < base.size()) {
    const std::size_t nl = base.find('\n', pos);
    cur = base.substr(pos, nl - pos + 1);
    pos = nl + 1;
    if (!done && cur.rfind(key + ":", 0) == 0) {
      // Drop the block's indented continuation lines too.
      while (pos < base.size() && base[pos] == ' ') pos = base.find('\n', pos) + 1;
      if (!line.empty()) out += line + "\n";
      done = true;
      continue;
    }
    out += cur;
  }
  if (!done && !line.empty()) out += line + "\n";
  return out;
}

struct ErrorRow {
  const char* what;
  std::string text;
  const char* key_path;
  const char* problem_part;
};

}  // namespace

TEST_CASE("every spec error names the key path and the problem", "[spec]") {
  const std::string regs3 = "regions:\n  g1: {type: sphere, center: [1, 9, 2], radius: 0.4}";
  std::string many = "regions:\n";
  for (int i = 0; i < 64; ++i) many += "  r" + std::to_string(i) + ": {type: sphere, center: [5, 5], radius: 0.1}\n";
  many.pop_back();
  const std::vector<ErrorRow> rows = {
      {"syntax", "dimension: 2\nbounds: [[0, 1]\n", "", "syntax error"},
      {"empty file", "", "", "empty"},
      {"not a mapping", "[1, 2]\n", "", "expected a mapping"},
      {"unknown top-level key", with("obstacles", "obstacle: []"), "obstacle", "did you mean \"obstacles\""},
      {"duplicate key", kBase2D + "dimension: 2\n", "dimension", "duplicate key"},
      {"two documents", kBase2D + "---\na: 1\n", "", "more than one YAML document"},
      {"missing dimension", with("dimension", ""), "dimension", "missing required key"},
      {"missing bounds", with("bounds", ""), "bounds", "missing required key"},
      {"missing start", with("start", ""), "start", "missing required key"},
      {"missing task", with("task", ""), "task", "missing required key"},
      {"dimension 4", with("dimension", "dimension: 4"), "dimension", "must be 2 or 3"},
      {"dimension not a number", with("dimension", "dimension: two"), "dimension", "expected an integer"},
      {"bounds per axis", with("bounds", "bounds: [[0, 1], [0, 1], [0, 1]]"), "bounds", "expected 2 [min, max] pairs"},
      {"bounds min > max", with("bounds", "bounds: [[0, 10], [10, 0]]"), "bounds[1]", "min > max"},
      {"bounds empty", with("bounds", "bounds: [[0, 0], [0, 10]]"), "bounds[0]", "empty range"},
      {"bounds NaN", with("bounds", "bounds: [[0, .nan], [0, 10]]"), "bounds[0][1]", "finite"},
      {"bounds inf", with("bounds", "bounds: [[-.inf, 10], [0, 10]]"), "bounds[0][0]", "finite"},
      {"bounds pair size", with("bounds", "bounds: [[0, 10, 3], [0, 10]]"), "bounds[0]", "got 3 numbers"},
      {"robot radius negative", with("robot", "robot: {radius: -0.1}"), "robot.radius", "negative radius"},
      {"robot unknown key", with("robot", "robot: {radius: 0.1, size: 2}"), "robot.size", "unknown key"},
      {"unknown shape type", with("obstacles", "obstacles:\n  - {type: cube, min: [2, 2], max: [3, 3]}"),
       "obstacles[0].type", "unknown shape type \"cube\" (expected box, sphere, cylinder, polygon)"},
      {"shape without type", with("obstacles", "obstacles:\n  - {min: [2, 2], max: [3, 3]}"), "obstacles[0].type",
       "missing required key"},
      {"shape not a mapping", with("obstacles", "obstacles:\n  - [2, 2]"), "obstacles[0]", "expected a shape mapping"},
      {"obstacles not a list", with("obstacles", "obstacles: {type: box}"), "obstacles", "expected a list"},
      {"point of the wrong dimension", with("obstacles", "obstacles:\n  - {type: box, min: [2, 2, 2], max: [3, 3]}"),
       "obstacles[0].min", "expected [x, y] (2 numbers), got 3 numbers"},
      {"box min > max", with("obstacles", "obstacles:\n  - {type: box, min: [2, 4], max: [3, 3]}"), "obstacles[0]",
       "min > max on axis y"},
      {"box missing max", with("obstacles", "obstacles:\n  - {type: box, min: [2, 2]}"), "obstacles[0].max",
       "missing required key"},
      {"box with a radius", with("obstacles", "obstacles:\n  - {type: box, min: [2, 2], max: [3, 3], radius: 1}"),
       "obstacles[0].radius", "unknown key \"radius\""},
      {"negative radius", with("obstacles", "obstacles:\n  - {type: sphere, center: [7, 7], radius: -0.5}"),
       "obstacles[0].radius", "negative radius"},
      {"zero radius", with("obstacles", "obstacles:\n  - {type: sphere, center: [7, 7], radius: 0}"),
       "obstacles[0].radius", "must be positive"},
      {"radius not a number", with("obstacles", "obstacles:\n  - {type: sphere, center: [7, 7], radius: big}"),
       "obstacles[0].radius", "expected a number"},
      {"quoted number", with("obstacles", "obstacles:\n  - {type: sphere, center: [7, 7], radius: \"0.5\"}"),
       "obstacles[0].radius", "got the string \"0.5\""},
      {"NaN coordinate", with("obstacles", "obstacles:\n  - {type: sphere, center: [.nan, 7], radius: 1}"),
       "obstacles[0].center[0]", "finite"},
      {"cylinder in 2D", with("obstacles", "obstacles:\n  - {type: cylinder, center: [5, 5], radius: 1, height: [0, 1]}"),
       "obstacles[0].type", "only in 3D"},
      {"2D polygon with height",
       with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[4, 4], [5, 4], [4, 5]], height: [0, 1]}"),
       "obstacles[0].height", "unknown key"},
      {"polygon not convex",
       with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[4, 4], [6, 5], [4, 6], [5, 5]]}"),
       "obstacles[0]", "not convex"},
      {"polygon too small", with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[4, 4], [6, 5]]}"),
       "obstacles[0].vertices", "at least 3 vertices"},
      {"polygon vertex in 3 numbers",
       with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[4, 4, 0], [6, 5], [4, 6]]}"),
       "obstacles[0].vertices[0]", "expected [x, y]"},
      {"polygon repeated vertex",
       with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[4, 4], [6, 5], [4, 4]]}"), "obstacles[0]",
       "same point"},
      {"3D polygon without height",
       with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[1, 1], [2, 1], [1, 2]]}", kBase3D),
       "obstacles[0].height", "needs height"},
      {"3D cylinder centre with z",
       with("obstacles", "obstacles:\n  - {type: cylinder, center: [5, 5, 1], radius: 0.4, height: [0, 3]}", kBase3D),
       "obstacles[0].center", "[x, y]"},
      {"3D cylinder height min > max",
       with("obstacles", "obstacles:\n  - {type: cylinder, center: [5, 5], radius: 0.4, height: [3, 0]}", kBase3D),
       "obstacles[0].height", "min > max"},
      {"3D region point in 2D",
       with("regions", "regions:\n  g1: {type: sphere, center: [1, 9], radius: 0.4}", kBase3D), "regions.g1.center",
       "expected [x, y, z] (3 numbers), got 2 numbers"},
      {"region outside the bounds", with("regions", "regions:\n  g1: {type: sphere, center: [9.8, 9], radius: 0.4}"),
       "regions.g1", "region outside the bounds"},
      {"3D region above the bounds",
       with("regions", "regions:\n  g1: {type: sphere, center: [1, 9, 3.8], radius: 0.4}", kBase3D), "regions.g1",
       "outside the bounds"},
      {"region name not an AP", with("regions", "regions:\n  G1: {type: sphere, center: [1, 9], radius: 0.4}"),
       "regions.G1", "not valid"},
      {"region name reserved", with("regions", "regions:\n  true: {type: sphere, center: [1, 9], radius: 0.4}"),
       "regions.true", "not valid"},
      {"duplicate region",
       with("regions",
            "regions:\n  g1: {type: sphere, center: [1, 9], radius: 0.4}\n  g1: {type: sphere, center: [2, 9], "
            "radius: 0.4}"),
       "regions.g1", "duplicate region name"},
      {"region named like the obstacle label",
       with("regions", "regions:\n  o: {type: sphere, center: [1, 9], radius: 0.4}"), "regions.o", "obstacle label"},
      {"regions not a mapping", with("regions", "regions: [1, 2]"), "regions", "expected a mapping"},
      {"too many regions", with("regions", many), "regions", "64 APs"},
      {"obstacle label not an AP", with("obstacle_label", "obstacle_label: \"O!\""), "obstacle_label", "not a valid name"},
      {"start inside an obstacle", with("start", "start: [2.5, 3]"), "start", "in collision with obstacles[0] (box)"},
      {"start touching an obstacle by the radius", with("start", "start: [1.95, 3]"), "start", "in collision"},
      {"start outside the bounds", with("start", "start: [-1, 3]"), "start", "outside the bounds"},
      {"start of the wrong dimension", with("start", "start: [1, 2, 3]"), "start", "expected [x, y] (2 numbers)"},
      {"start unknown region", with("start", "start: g9"), "start", "unknown region \"g9\" (defined regions: g1, g2)"},
      {"start a number", with("start", "start: 5"), "start", "expected coordinates [x, y] or a region name"},
      {"start region centre in an obstacle",
       with("regions", "regions:\n  g1: {type: box, min: [2, 2], max: [3, 3]}", with("start", "start: g1")), "start",
       "centre [2.5, 2.5] of region \"g1\""},
      {"start_label already a region", with("start_label", "start_label: g1"), "start_label", "already a region"},
      {"start_label is the obstacle label", with("start_label", "start_label: o"), "start_label", "obstacle label"},
      {"start_label not an AP", with("start_label", "start_label: \"9x\""), "start_label", "not a valid name"},
      {"start_label unknown key", with("start_label", "start_label: {name: ginit, size: 1}"), "start_label.size",
       "unknown key"},
      {"start_label without name", with("start_label", "start_label: {radius: 1}"), "start_label.name",
       "missing required key"},
      {"start_label negative radius", with("start_label", "start_label: {name: ginit, radius: -1}"),
       "start_label.radius", "negative radius"},
      {"task empty", with("task", "task: \"  \""), "task", "empty formula"},
      {"task a list", with("task", "task: [a, b]"), "task", "expected a string"},
      {"planner unknown key", with("planner", "planner: {stepsize: 1}"), "planner.stepsize", "did you mean \"step\""},
      {"planner not a mapping", with("planner", "planner: 3"), "planner", "expected a mapping"},
      {"planner step negative", with("planner", "planner: {step: -1}"), "planner.step", "must be positive"},
      {"planner iterations 0", with("planner", "planner: {iterations: 0}"), "planner.iterations", "must be in [1, 1000000000]"},
      {"planner iterations 1e10", with("planner", "planner: {iterations: 10000000000}"), "planner.iterations",
       "must be in [1, 1000000000], got 10000000000"},
      {"planner iterations fractional", with("planner", "planner: {iterations: 2.5}"), "planner.iterations",
       "expected an integer"},
      {"planner seed negative", with("planner", "planner: {seed: -1}"), "planner.seed", ">= 0"},
      {"planner beta zero", with("planner", "planner: {beta: 0}"), "planner.beta", "must be positive"},
      {"planner beta NaN", with("planner", "planner: {beta: .nan}"), "planner.beta", "finite"},
      {"planner goal_bias > 1", with("planner", "planner: {goal_bias: 1.5}"), "planner.goal_bias", "[0, 1]"},
      {"planner time_limit 0", with("planner", "planner: {time_limit: 0}"), "planner.time_limit", "must be positive"},
      {"planner relax not a bool", with("planner", "planner: {relax: maybe}"), "planner.relax", "true or false"},
      {"planner rewire_factor negative", with("planner", "planner: {rewire_factor: -2}"), "planner.rewire_factor",
       "must be positive"},
      {"planner suffix_weight negative", with("planner", "planner: {suffix_weight: -1}"), "planner.suffix_weight",
       ">= 0"},
      // Limits (issue 16): numbers whose squares the planner cannot hold, precision, sizes.
      {"huge coordinate (the 1e155 SIGSEGV)", with("start", "start: [1e155, 0.5]"), "start[0]",
       "exceeds the limit 1e+09"},
      {"huge bounds", with("bounds", "bounds: [[-1.7e308, 1.7e308], [0, 10]]"), "bounds[0][0]", "exceeds the limit"},
      {"huge radius", with("robot", "robot: {radius: 1e300}"), "robot.radius", "exceeds the limit"},
      {"huge planner number", with("planner", "planner: {beta: 1e300}"), "planner.beta", "exceeds the limit"},
      {"bounds too thin for their coordinates", with("bounds", "bounds: [[1e8, 100000000.00001], [0, 10]]"),
       "bounds[0]", "too short for its coordinates"},
      {"step below its limit", with("planner", "planner: {step: 1e-300}"), "planner.step", "below the limit"},
      {"bow-tie polygon", with("obstacles", "obstacles:\n  - {type: polygon, vertices: [[4, 4], [6, 6], [6, 4], [4, 6]]}"),
       "obstacles[0].vertices", "edges 0 and 2 cross (a self-intersecting polygon"},
      {"deep YAML", with("obstacles", "obstacles: " + std::string(200, '[') + std::string(200, ']')), "",
       "nested 200 deep exceed the limit of 64 levels"},
      {"non-UTF-8 byte", with("task", "task: \"F g1 \xff\""), "", "not UTF-8 text: invalid byte 0xFF"},
      {"overlong UTF-8", with("task", "task: \"F g1 \xc0\xaf\""), "", "not UTF-8 text: invalid byte 0xC0"},
  };
  for (const auto& row : rows) {
    INFO(row.what << "\n--- spec ---\n" << row.text);
    bool threw = false;
    try {
      (void)parse_spec(row.text, "case.yaml");
    } catch (const SpecError& e) {
      threw = true;
      INFO("message: " << e.what());
      CHECK(e.file() == "case.yaml");
      CHECK(e.key_path() == row.key_path);
      CHECK(e.problem().find(row.problem_part) != std::string::npos);
      CHECK(std::string(e.what()).rfind("case.yaml: ", 0) == 0);
    }
    CHECK(threw);
  }
}

TEST_CASE("error message format", "[spec]") {
  const std::string text = with("obstacles", "obstacles:\n  - {type: box, min: [2, 2], max: [3, 6]}\n  - {type: cube}");
  try {
    (void)parse_spec(text, "car.yaml");
    FAIL("no error");
  } catch (const SpecError& e) {
    CHECK(std::string(e.what()) ==
          "car.yaml: obstacles[1].type: unknown shape type \"cube\" (expected box, sphere, cylinder, polygon) "
          "(line 7, column 12)");
    CHECK(e.line() == 7);
    CHECK(e.column() == 12);
  }
}

TEST_CASE("a valid spec and its defaults", "[spec]") {
  const Spec s = parse_spec(kBase2D, "base.yaml");
  CHECK(s.source == "base.yaml");
  CHECK(s.workspace.dimension == 2);
  CHECK(s.workspace.bounds.max == Point(10, 10, 0));
  CHECK(s.workspace.robot_radius == 0.1);
  CHECK(s.workspace.obstacle_label == "o");
  REQUIRE(s.workspace.obstacles.size() == 2);
  CHECK(s.workspace.obstacles[1].kind == ShapeKind::sphere);
  REQUIRE(s.workspace.regions.size() == 2);
  CHECK(s.workspace.regions[0].name == "g1");  // file order kept
  CHECK(s.start == Point(0.5, 0.5, 0));
  CHECK(s.task == "G !o & F (g1 & F g2)");
  CHECK(s.task_line == 11);
  CHECK(s.defined_aps() == std::vector<std::string>{"g1", "g2", "o"});
  const auto& p = s.planner;
  REQUIRE(p.step);
  CHECK(*p.step == Approx(mvltl::spec::kAutoStepFraction * 10));
  CHECK(p.iterations == 5000);
  CHECK(p.seed == 0);
  CHECK_FALSE(p.beta);
  CHECK_FALSE(p.time_limit);
  CHECK(p.goal_bias == 0.9);
  CHECK(p.rewire_factor == 1.1);
  CHECK(p.suffix_weight == 1.0);
  CHECK(p.relax);
}

TEST_CASE("optional keys", "[spec]") {
  SECTION("no robot, no obstacles, no regions, null lists") {
    const Spec s = parse_spec("dimension: 2\nbounds: [[0, 1], [0, 1]]\nstart: [0.5, 0.5]\nobstacles:\nregions:\n"
                              "task: \"F a\"\n");
    CHECK(s.workspace.robot_radius == 0.0);
    CHECK(s.workspace.obstacles.empty());
  }
  SECTION("start as a region name uses its centre") {
    const Spec s = parse_spec(with("start", "start: g2"));
    CHECK(s.start == Point(8.5, 1.5, 0));
    CHECK(s.start_region == std::optional<std::string>("g2"));
  }
  SECTION("start_label: a name, default radius") {
    const Spec s = parse_spec(with("start_label", "start_label: ginit"));
    REQUIRE(s.start_label);
    CHECK(s.start_label->radius == Approx(mvltl::spec::kStartLabelRadiusFraction * 10));
    REQUIRE(s.workspace.regions.size() == 3);
    CHECK(s.workspace.regions.back().name == "ginit");
    CHECK(s.workspace.regions.back().shape.center == s.start);
    CHECK(s.defined_aps() == std::vector<std::string>{"g1", "g2", "ginit", "o"});
  }
  SECTION("start_label: name and radius") {
    const Spec s = parse_spec(with("start_label", "start_label: {name: home, radius: 0.25}"));
    CHECK(s.workspace.regions.back().shape.radius == 0.25);
  }
  SECTION("planner settings and lexicographic beta") {
    const Spec s = parse_spec(with("planner",
                                   "planner: {step: 0.5, iterations: 100, seed: 7, beta: 1000, time_limit: 2.5, "
                                   "goal_bias: 0, rewire_factor: 2, suffix_weight: 0.5, relax: false}"));
    CHECK(*s.planner.step == 0.5);
    CHECK(s.planner.iterations == 100);
    CHECK(s.planner.seed == 7);
    CHECK(s.planner.beta == std::optional<double>(1000));
    CHECK(s.planner.time_limit == std::optional<double>(2.5));
    CHECK(s.planner.goal_bias == 0);
    CHECK_FALSE(s.planner.relax);
    CHECK_FALSE(parse_spec(with("planner", "planner: {beta: .inf}")).planner.beta);
    CHECK_FALSE(parse_spec(with("planner", "planner: {beta: null}")).planner.beta);
  }
  SECTION("custom obstacle label and description") {
    const Spec s = parse_spec(with("obstacle_label", "obstacle_label: obst", with("description", "description: hi")));
    CHECK(s.workspace.obstacle_label == "obst");
    CHECK(s.description == "hi");
  }
  SECTION("3D with every shape kind") {
    const Spec s = parse_spec(kBase3D);
    CHECK(s.workspace.obstacles[0].kind == ShapeKind::cylinder);
    CHECK(s.workspace.obstacles[1].kind == ShapeKind::polygon);
    CHECK(s.workspace.obstacles[1].zmax == 2.0);
  }
}

TEST_CASE("JSON specs are accepted", "[spec]") {
  const std::string json = R"J({
	"dimension": 2,
	"bounds": [[0, 10], [0, 10]],
	"robot": {"radius": 0.1},
	"start": [0.5, 0.5],
	"obstacles": [{"type": "box", "min": [2, 2], "max": [3, 6]},
	              {"type": "sphere", "center": [7, 7], "radius": 0.5}],
	"regions": {"g1": {"type": "sphere", "center": [1, 9], "radius": 0.4},
	            "g2": {"type": "box", "min": [8, 1], "max": [9, 2]}},
	"task": "G !o & F (g1 & F g2)"
})J";
  const Spec j = parse_spec(json, "base.json");
  const Spec y = parse_spec(kBase2D, "base.yaml");
  CHECK(j == y);
  // JSON errors are reported the same way.
  try {
    (void)parse_spec(R"({"dimension": 2, "bounds": [[0, 1], [0, 1]], "start": [0.5, 0.5], "task": "F a",
                         "obstacles": [{"type": "cube"}]})",
                     "bad.json");
    FAIL("no error");
  } catch (const SpecError& e) {
    CHECK(e.key_path() == "obstacles[0].type");
  }
}

// JSON text (first character `{`) takes the fast path (spec/json_node.hpp); the same text after
// a blank line is not JSON-first and goes through yaml-cpp. Both must give the same spec, or
// the same error: file, key path, problem, and the position (one line lower through YAML).
TEST_CASE("JSON fast path: the same specs and errors as the YAML reading of the same text", "[spec]") {
  const std::string base = R"J({
  "description": "caf\u00e9 \"x\"",
  "dimension": 2,
  "bounds": [[0, 10], [0, 10.0]],
  "robot": {"radius": 0.1},
  "start": [0.5, 0.5],
  "obstacles": [{"type": "box", "min": [2, 2], "max": [3, 6]}, {"type": "polygon", "vertices": [[5, 5], [6, 5], [5.5, 6]]}, {"type": "sphere", "center": [7, 7], "radius": 5e-1}],
  "regions": {"g1": {"type": "sphere", "center": [1, 9], "radius": 0.4}, "g2": {"type": "box", "min": [8, 1], "max": [9, 2]}},
  "start_label": {"name": "home", "radius": 0.2},
  "task": "G !o & F (g1 & F g2)",
  "planner": {"iterations": 300, "seed": 3, "beta": null, "relax": true, "goal_bias": 0.5}
})J";
  // The line of `base` holding `field` replaced by `value` (each field is one line).
  auto edit = [&](const std::string& field, const std::string& value) {
    const std::size_t at = base.find("\"" + field + "\":");
    REQUIRE(at != std::string::npos);
    return base.substr(0, at) + value + base.substr(base.find('\n', at));
  };
  auto parse_both = [](const std::string& text) {
    INFO(text);
    const Spec json = parse_spec(text, "w.json");
    const Spec yaml = parse_spec("\n" + text, "w.json");
    CHECK(json == yaml);
    CHECK(json.task_line + 1 == yaml.task_line);
    CHECK(json.task_column == yaml.task_column);
    return json;
  };
  const Spec s = parse_both(base);
  CHECK(s.description == "caf\u00e9 \"x\"");
  CHECK(s.planner.iterations == 300);
  CHECK(s.workspace.obstacles.size() == 3);
  CHECK(s.task_line == 10);
  CHECK(parse_both(spec_to_json(s)) == s);
  CHECK(parse_both(edit("start", R"("start": "g1",)")).start_region == "g1");

  const std::vector<std::string> broken{
      edit("dimension", R"("dimension": null,)"),
      edit("dimension", R"("dimension": 2.5,)"),
      edit("bounds", R"("bounds": [[0, 10]],)"),
      edit("bounds", R"("bounds": [[0, 10], [3, 3]],)"),
      edit("robot", R"("robot": {"radius": "0.1"},)"),
      edit("robot", R"("robot": {"radius": 1e10},)"),
      edit("robot", R"("robot": {"radius": 0.1, "radius": 0.2},)"),
      edit("robot", R"("robot": {"radius": -0.1, "size": 1},)"),
      edit("start", R"("start": "5",)"),
      edit("start", R"("start": 5,)"),
      edit("start", R"("start": true,)"),
      edit("start", R"("start": [2.5, 3],)"),
      edit("start", R"("start": [0.5, 0.5, 0.5],)"),
      edit("obstacles", R"("obstacles": [{"type": "cube"}],)"),
      edit("obstacles", R"("obstacles": [{"type": "box", "min": [2, 2], "max": [1, 6]}],)"),
      edit("obstacles", R"("obstacles": [{"type": "polygon", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}],)"),
      edit("obstacles", R"("obstacles": [{"type": "cylinder", "center": [1, 1], "radius": 1, "height": [0, 1]}],)"),
      edit("obstacles", R"("obstacles": {"type": "box"},)"),
      edit("regions", R"("regions": {"G1": {"type": "sphere", "center": [1, 9], "radius": 0.4}},)"),
      edit("regions", R"("regions": {"g1": {"type": "sphere", "center": [1, 19], "radius": 0.4}},)"),
      edit("start_label", R"("start_label": {"name": "g1"},)"),
      edit("start_label", R"("start_label": {"name": "s", "radius": 0},)"),
      edit("task", R"("task": " ",)"),
      edit("task", R"("task": [7],)"),
      edit("planner", R"("planner": {"stepsize": 1})"),
      edit("planner", R"("planner": {"iterations": 1.5})"),
      edit("planner", R"("planner": {"iterations": 1e3})"),
      edit("planner", R"("planner": {"seed": -1})"),
      edit("planner", R"("planner": {"relax": 1})"),
      edit("planner", R"("planner": {"relax": "true"})"),
      edit("planner", R"("planner": {"beta": -2})"),
      edit("planner", R"("planner": {"goal_bias": [0.5]})"),
      edit("planner", R"("planner": {"step": 1e-9})"),
      R"J({"dimension": 2, "bounds": [[0, 1], [0, 1]],
  "start": [0.5, 0.5]})J",
  };
  for (const std::string& text : broken) {
    INFO(text);
    CHECK(nlohmann::json::accept(text));  // (so it takes the fast path)
    std::optional<SpecError> json, yaml;
    try {
      (void)parse_spec(text, "w.json");
    } catch (const SpecError& e) {
      json = e;
    }
    try {
      (void)parse_spec("\n" + text, "w.json");
    } catch (const SpecError& e) {
      yaml = e;
    }
    REQUIRE(json);
    REQUIRE(yaml);
    INFO(json->what());
    INFO(yaml->what());
    CHECK(json->key_path() == yaml->key_path());
    CHECK(json->problem() == yaml->problem());
    CHECK(json->line() + 1 == yaml->line());
    CHECK(json->column() == yaml->column());
    CHECK(json->line() > 0);
  }
}

TEST_CASE("JSON fast path: text that only looks like JSON is read as YAML", "[spec]") {
  // YAML flow style, a comment, a trailing comma: not JSON, so yaml-cpp reads them as always.
  const Spec flow = parse_spec("{dimension: 2, bounds: [[0, 10], [0, 10]], start: [1, 1], task: F g,\n"
                               " regions: {g: {type: sphere, center: [5, 5], radius: 1}}}  # flow style\n",
                               "flow.yaml");
  CHECK(flow.task == "F g");
  CHECK(parse_spec(R"({"dimension": 2, "bounds": [[0, 10], [0, 10]], "start": [1, 1], "task": "F o",})") .task == "F o");
  try {
    (void)parse_spec("{\"dimension\": 2,\n \"bounds\": [[0, 10]\n", "cut.json");
    FAIL("no error");
  } catch (const SpecError& e) {
    CHECK(e.problem().rfind("syntax error: ", 0) == 0);  // yaml-cpp's message, as before
  }
}

TEST_CASE("spec_to_json round trip", "[spec]") {
  const std::string rich2d = with("start_label", "start_label: {name: ginit, radius: 0.3}",
                                  with("obstacles",
                                       "obstacles:\n  - {type: polygon, vertices: [[4, 4], [4, 5], [5, 4]]}\n"
                                       "  - {type: sphere, center: [7.1234567890123, 7], radius: 0.3333333333333333}",
                                       with("planner", "planner: {beta: 12.5, time_limit: 3, seed: 42}")));
  for (const std::string& text : {kBase2D, kBase3D, rich2d, with("start", "start: g1")}) {
    const Spec s = parse_spec(text, "in.yaml");
    const std::string json = spec_to_json(s);
    INFO(json);
    const Spec back = parse_spec(json, "out.json");
    CHECK(back == s);
    CHECK(spec_to_json(back) == json);
  }
  const Spec s = parse_spec(rich2d);
  const std::string json = spec_to_json(s);
  CHECK(json.find("\"ginit\"") != std::string::npos);
  CHECK(json.find("\"regions\": {\n    \"g1\"") != std::string::npos);
  CHECK(json.find("\"beta\": 12.5") != std::string::npos);
}

TEST_CASE("check_task_aps names unknown APs and lists the defined ones", "[spec]") {
  const Spec s = parse_spec(kBase2D, "car.yaml");
  CHECK_NOTHROW(check_task_aps(s, {"o", "g1", "g2"}));
  try {
    check_task_aps(s, {"g1", "g4", "g4", "g5"});
    FAIL("no error");
  } catch (const SpecError& e) {
    CHECK(e.key_path() == "task");
    CHECK(e.line() == 11);
    CHECK(e.problem().find("\"g4\", \"g5\" are used in the task but not defined (defined: g1, g2, o") !=
          std::string::npos);
  }
}

TEST_CASE("load_spec reads files and reports unreadable ones", "[spec]") {
  const std::string path = "mvltl_test_spec_tmp.yaml";
  {
    std::ofstream out(path);
    out << kBase2D;
  }
  const Spec s = load_spec(path);
  CHECK(s.source == path);
  CHECK(s == parse_spec(kBase2D));
  std::remove(path.c_str());
  try {
    (void)load_spec("no/such/spec.yaml");
    FAIL("no error");
  } catch (const SpecError& e) {
    CHECK(e.file() == "no/such/spec.yaml");
    CHECK(e.problem().find("cannot read") != std::string::npos);
  }
}

TEST_CASE("a non-UTF-8 byte is reported with its line and column", "[spec]") {
  try {
    (void)parse_spec(with("task", "task: \"F g1 \xff\""), "bad.yaml");
    FAIL("no error");
  } catch (const SpecError& e) {
    CHECK(e.line() == 11);
    CHECK(e.column() == 13);
  }
}

TEST_CASE("read_input_file: directories, devices that never end, missing files", "[spec]") {
  using mvltl::spec::read_input_file;
  auto problem = [](const std::string& path) {
    try {
      (void)read_input_file(path);
    } catch (const SpecError& e) {
      CHECK(e.file() == path);
      return e.problem();
    }
    return std::string("no error");
  };
  CHECK(problem("/tmp") == "is a directory, not a file");
  CHECK(problem("/dev/zero").find("larger than the limit of 16 MiB") != std::string::npos);  // and no hang
  CHECK(problem("/nonexistent/x.yaml").find("cannot read the file") == 0);
  CHECK_THROWS_WITH(load_spec("/tmp"), Catch::Contains("/tmp: is a directory, not a file"));
}

TEST_CASE("formula_error_text: position, caret and a hint for Unicode operators", "[spec]") {
  using mvltl::spec::formula_error_text;
  CHECK(formula_error_text("F (a &", 7, "expected a formula") ==
        "malformed formula at column 7: expected a formula\n  F (a &\n        ^");
  const std::string unicode = "F a \u2227 G b";  // F a AND G b
  const std::string text = formula_error_text(unicode, 5, "unexpected character byte 226");
  CHECK(text.find("write & for \u2227") != std::string::npos);
  CHECK(formula_error_text("F a \u00e9", 5, "x").find("the formula must be ASCII") != std::string::npos);
  // A long formula: the window around the column, the caret under the column's character.
  std::string deep;
  for (int i = 0; i < 3000; ++i) deep += "X ";
  deep += "a";
  const std::string long_text = formula_error_text(deep, 3999, "formula nested too deeply");
  CHECK(long_text.size() < 300);
  const auto line2 = long_text.find('\n'), line3 = long_text.find('\n', line2 + 1);
  const std::string shown = long_text.substr(line2 + 3, line3 - line2 - 3), caret = long_text.substr(line3 + 3);
  CHECK(shown.rfind("...", 0) == 0);
  CHECK(shown.substr(shown.size() - 3) == "...");
  CHECK(caret.back() == '^');
  CHECK(shown.substr(caret.size() - 1, 3) == deep.substr(3998, 3));  // the caret points at column 3999
}

TEST_CASE("check_planner_options holds overrides to the documented ranges", "[spec]") {
  using mvltl::spec::check_planner_options;
  Spec s = parse_spec(kBase2D, "base.yaml");
  CHECK_NOTHROW(check_planner_options(s));
  auto message = [&](auto change) {
    Spec t = s;
    change(t.planner);
    try {
      check_planner_options(t);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message([](auto& o) { o.beta = 0.0; }).rfind("planner option beta must be positive", 0) == 0);
  CHECK(message([](auto& o) { o.beta = -std::numeric_limits<double>::infinity(); }).find("got -inf") != std::string::npos);
  CHECK(message([](auto& o) { o.suffix_trees = 0; }) == "planner option suffix_trees must be in [1, 64], got 0");
  CHECK(message([](auto& o) { o.max_automaton_states = -1; }).find("in [0, 2147483647] (0: no limit)") != std::string::npos);
  CHECK(message([](auto& o) { o.time_limit = 0.0; }).rfind("planner option time_limit must be", 0) == 0);
  CHECK(message([](auto& o) { o.step = 1e-300; }).find("below the limit") != std::string::npos);
  CHECK(message([](auto& o) { o.step = 1e300; }).find("at most 1e+09") != std::string::npos);
  CHECK(message([](auto& o) { o.iterations = 0; }).find("iterations must be in [1, 1000000000]") != std::string::npos);
  CHECK(message([](auto& o) { o.iterations = 10000000000; }).find("iterations must be in [1, 1000000000]") != std::string::npos);
}

TEST_CASE("world_fingerprint: the world, not the task, robot or planner", "[spec]") {
  using mvltl::spec::world_fingerprint;
  const std::string base = world_fingerprint(parse_spec(kBase2D, "a.yaml"));
  CHECK(base.size() == 16);
  CHECK(world_fingerprint(parse_spec(kBase2D, "other-name.yaml")) == base);
  CHECK(world_fingerprint(parse_spec(with("task", "task: \"F g2\""))) == base);
  CHECK(world_fingerprint(parse_spec(with("robot", "robot: {radius: 0.3}"))) == base);
  CHECK(world_fingerprint(parse_spec(with("planner", "planner: {seed: 4}"))) == base);
  CHECK(world_fingerprint(parse_spec(with("start", "start: [0.6, 0.5]"))) != base);
  CHECK(world_fingerprint(parse_spec(with("bounds", "bounds: [[0, 11], [0, 10]]"))) != base);
  CHECK(world_fingerprint(parse_spec(spec_to_json(parse_spec(kBase2D)))) == base);  // stable through JSON
}
