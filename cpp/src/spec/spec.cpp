// Spec loader and validator (docs/spec_format.md). One recursive-descent pass over the
// yaml-cpp tree, or over the JSON fast path's tree for JSON text (json_node.hpp); every check
// names the key path and the source position of the node.
#include "mvltl/spec/spec.hpp"

#include "json_node.hpp"

#include "mvltl/geometry/fcl_collision_checker.hpp"
#include "mvltl/spec/occupancy_map.hpp"
#include "mvltl/spec/option_ranges.hpp"

#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>

namespace mvltl::spec {

using geometry::Point;
using geometry::Shape;

namespace {

std::string format_message(const std::string& file, const std::string& path, const std::string& problem, int line,
                           int column) {
  std::string m = file + ": ";
  if (!path.empty()) m += path + ": ";
  m += problem;
  if (line > 0) m += " (line " + std::to_string(line) + ", column " + std::to_string(column) + ")";
  return m;
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string in_quotes(const std::string& s) { return "\"" + s + "\""; }

// A limit in messages: 1e+09, not 1000000000.
std::string limit_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string join(const std::vector<std::string>& items, const std::string& sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

std::string point_text(const Point& p, int dim) {
  std::string s = "[";
  for (int i = 0; i < dim; ++i) s += (i ? ", " : "") + num(p[i]);
  return s + "]";
}

// Levenshtein distance, for "did you mean" hints on unknown keys.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

bool valid_ap_name(const std::string& s) {
  static const std::regex re("[a-z_][A-Za-z0-9_]*");
  static const std::set<std::string> reserved{"true", "false", "xor", "implies", "equiv"};
  return std::regex_match(s, re) && reserved.count(s) == 0;
}

// Proper crossing of segments ab and cd (interiors meet at one point; touching and collinear
// overlap are left to the convexity check of Shape::polygon).
bool segments_cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  auto orient = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    const double v = (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
    return (v > 0) - (v < 0);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return o1 * o2 < 0 && o3 * o4 < 0;
}

// The first pair (i, j) of non-adjacent polygon edges (edge i: vertex i -> i+1) that cross.
// O(n^2) in the vertices, bounded by kMaxPolygonVertices.
std::optional<std::pair<std::size_t, std::size_t>> crossing_edges(const std::vector<Eigen::Vector2d>& v) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (segments_cross(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) return std::make_pair(i, j);
    }
  return std::nullopt;
}

const char* const kApRule =
    "an atomic proposition name starts with a lowercase letter or _, continues with letters, digits or _, "
    "and is not true/false";

// The validator, over YAML::Node or over detail::JsonNode (the JSON fast path, json_node.hpp):
// one copy of every check, whichever parser read the text.
template <class Node>
class Parser {
 public:
  explicit Parser(std::string file) : file_(std::move(file)) {}

  /// YAML text (Node = Node): its one document, validated.
  Spec parse(const std::string& text);
  /// The spec of a document's root mapping.
  Spec spec(const Node& root);
  /// One shape (the spec schema: box, sphere, cylinder, polygon) of a `dimension`-D workspace.
  Shape parse_one_shape(const std::string& text, int dimension) {
    dim_ = dimension;
    Node n;
    try {
      n = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
      throw SpecError(file_, "", "syntax error: " + e.msg);
    }
    return shape(n, "shape");
  }

 private:
  std::string file_;
  int dim_ = 2;

  [[noreturn]] void fail(const Node& at, const std::string& path, const std::string& problem) const {
    int line = 0, column = 0;
    if (at.IsDefined()) {
      const YAML::Mark m = at.Mark();
      if (!m.is_null()) line = m.line + 1, column = m.column + 1;
    }
    throw SpecError(file_, path, problem, line, column);
  }

  static std::string child(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
  static std::string item(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

  static std::string describe(const Node& n) {
    if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a mapping";
    if (n.Tag() == "!") return "the string " + in_quotes(n.Scalar());
    return n.Scalar();
  }

  // Map checks: a mapping, no duplicate keys, no key outside `allowed`.
  void check_map(const Node& n, const std::string& path, const std::vector<std::string>& allowed,
                 const std::string& what) const {
    if (!n.IsMap()) fail(n, path, "expected a mapping (" + what + "), got " + describe(n));
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, path, "keys must be plain names");
      const std::string key = it->first.Scalar();
      if (!seen.insert(key).second) fail(it->first, child(path, key), "duplicate key");
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      // Hint: the closest allowed key within 2 edits, else one that is a prefix of the key
      // or has it as a prefix (stepsize -> step).
      std::string hint;
      std::size_t best = 3;
      for (const auto& a : allowed) {
        const std::size_t d = edit_distance(key, a);
        if (d < best) best = d, hint = a;
      }
      if (hint.empty())
        for (const auto& a : allowed)
          if (std::min(a.size(), key.size()) >= 3 && (key.rfind(a, 0) == 0 || a.rfind(key, 0) == 0)) {
            hint = a;
            break;
          }
      if (!hint.empty()) hint = "did you mean " + in_quotes(hint) + "? ";
      std::vector<std::string> q;
      for (const auto& a : allowed) q.push_back(a);
      fail(it->first, child(path, key), "unknown key " + in_quotes(key) + " (" + hint + "expected one of: " + join(q) + ")");
    }
  }

  Node required(const Node& map, const std::string& path, const std::string& key,
                      const std::string& what) const {
    const Node v = map[key];
    if (!v.IsDefined()) fail(map, child(path, key), "missing required key (" + what + ")");
    return v;
  }

  double number(const Node& n, const std::string& path) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(n, path, "expected a number, got " + describe(n));
    double v = 0.0;
    if (!detail::decode(n, v)) fail(n, path, "expected a number, got " + describe(n));
    if (!std::isfinite(v)) fail(n, path, "must be a finite number, got " + n.Scalar());
    if (std::abs(v) > kMaxMagnitude)
      fail(n, path, "magnitude " + n.Scalar() + " exceeds the limit " + limit_text(kMaxMagnitude) +
                        " of numbers in a spec (rescale the workspace, e.g. to metres)");
    return v;
  }

  // A number where .inf is allowed (beta); NaN is still an error.
  double number_or_inf(const Node& n, const std::string& path) const {
    if (double v = 0.0; n.IsScalar() && n.Tag() != "!" && detail::decode(n, v) && std::isinf(v) && v > 0) return v;
    return number(n, path);
  }

  // A number of the planner option range `r` (+inf where the range allows it).
  double ranged_number(const Node& n, const std::string& path, const OptionRange& r) const {
    const double v = r.inf_allowed ? number_or_inf(n, path) : number(n, path);
    if (!within(r, v)) fail(n, path, "must be " + range_text(r) + ", got " + value_text(r, v));
    return v;
  }

  long long ranged_integer(const Node& n, const std::string& path, const OptionRange& r) const {
    const long long i = integer(n, path);
    if (!within(r, static_cast<double>(i))) fail(n, path, "must be " + range_text(r) + ", got " + std::to_string(i));
    return i;
  }

  long long integer(const Node& n, const std::string& path) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(n, path, "expected an integer, got " + describe(n));
    long long v = 0;
    if (!detail::decode(n, v)) fail(n, path, "expected an integer, got " + describe(n));
    return v;
  }

  bool boolean(const Node& n, const std::string& path) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(n, path, "expected true or false, got " + describe(n));
    bool v = false;
    if (!detail::decode(n, v)) fail(n, path, "expected true or false, got " + describe(n));
    return v;
  }

  std::string string(const Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected a string, got " + describe(n));
    return n.Scalar();
  }

  std::string ap_name(const Node& n, const std::string& path) const {
    const std::string s = string(n, path);
    if (!valid_ap_name(s)) fail(n, path, in_quotes(s) + " is not a valid name (" + kApRule + ")");
    return s;
  }

  // A list of exactly `count` numbers; `shape` says what the list is, e.g. "[x, y]".
  Point vector(const Node& n, const std::string& path, int count, const std::string& shape) const {
    if (!n.IsSequence())
      fail(n, path, "expected " + shape + " (" + std::to_string(count) + " numbers), got " + describe(n));
    if (static_cast<int>(n.size()) != count)
      fail(n, path,
           "expected " + shape + " (" + std::to_string(count) + " numbers), got " + std::to_string(n.size()) +
               " numbers");
    Point p = Point::Zero();
    for (int i = 0; i < count; ++i) p[i] = number(n[i], item(path, i));
    return p;
  }

  Point point(const Node& n, const std::string& path) const {
    return vector(n, path, dim_, dim_ == 2 ? "[x, y]" : "[x, y, z]");
  }

  // [lo, hi] with lo < hi.
  std::pair<double, double> range(const Node& n, const std::string& path, const std::string& what) const {
    const Point p = vector(n, path, 2, what);
    if (p[0] > p[1]) fail(n, path, "min > max (" + num(p[0]) + " > " + num(p[1]) + ")");
    if (p[0] == p[1]) fail(n, path, "empty range: min == max (" + num(p[0]) + ")");
    return {p[0], p[1]};
  }

  Shape shape(const Node& n, const std::string& path) const;
  geometry::Aabb bounds(const Node& n, const std::string& path) const;
  PlannerOptions planner(const Node& n, const std::string& path) const;
  void planner_number(PlannerOptions& o, const std::string& key, const Node& v, const std::string& p) const;
};

template <class Node>
Shape Parser<Node>::shape(const Node& n, const std::string& path) const {
  if (!n.IsMap()) fail(n, path, "expected a shape mapping such as {type: box, min: [...], max: [...]}, got " + describe(n));
  const Node type_node = n["type"];
  if (!type_node.IsDefined()) fail(n, child(path, "type"), "missing required key (box, sphere, cylinder or polygon)");
  const std::string type = string(type_node, child(path, "type"));
  const std::string tpath = child(path, "type");
  auto guarded = [&](auto&& make) -> Shape {
    try {
      return make();
    } catch (const std::invalid_argument& e) {
      fail(n, path, e.what());
    }
  };
  if (type == "box") {
    check_map(n, path, {"type", "min", "max"}, "a box: type, min, max");
    const Point lo = point(required(n, path, "min", "the lower corner"), child(path, "min"));
    const Point hi = point(required(n, path, "max", "the upper corner"), child(path, "max"));
    for (int i = 0; i < dim_; ++i)
      if (!(lo[i] < hi[i])) {
        const std::string axis(1, "xyz"[i]);
        fail(n, path,
             std::string(lo[i] > hi[i] ? "min > max" : "empty box: min == max") + " on axis " + axis + " (" +
                 num(lo[i]) + (lo[i] > hi[i] ? " > " : " == ") + num(hi[i]) + ")");
      }
    return guarded([&] { return Shape::box(dim_, lo, hi); });
  }
  if (type == "sphere") {
    check_map(n, path, {"type", "center", "radius"}, "a sphere: type, center, radius");
    const Point c = point(required(n, path, "center", "the centre"), child(path, "center"));
    const Node rn = required(n, path, "radius", "the radius");
    const double r = number(rn, child(path, "radius"));
    if (r < 0) fail(rn, child(path, "radius"), "negative radius " + num(r));
    if (r == 0) fail(rn, child(path, "radius"), "radius must be positive, got 0");
    return guarded([&] { return Shape::sphere(dim_, c, r); });
  }
  if (type == "cylinder") {
    if (dim_ != 3) fail(type_node, tpath, "a cylinder exists only in 3D (use a sphere for a disc in 2D)");
    check_map(n, path, {"type", "center", "radius", "height"}, "a cylinder: type, center, radius, height");
    const Node cn = required(n, path, "center", "the axis position [x, y]");
    if (cn.IsSequence() && cn.size() == 3)
      fail(cn, child(path, "center"), "expected [x, y] (2 numbers; a cylinder's z extent is its height), got 3 numbers");
    const Point c = vector(cn, child(path, "center"), 2, "[x, y]");
    const Node rn = required(n, path, "radius", "the radius");
    const double r = number(rn, child(path, "radius"));
    if (r < 0) fail(rn, child(path, "radius"), "negative radius " + num(r));
    if (r == 0) fail(rn, child(path, "radius"), "radius must be positive, got 0");
    const auto h = range(required(n, path, "height", "[zmin, zmax]"), child(path, "height"), "[zmin, zmax]");
    return guarded([&] { return Shape::cylinder(c.head<2>(), r, h.first, h.second); });
  }
  if (type == "polygon") {
    if (dim_ == 2)
      check_map(n, path, {"type", "vertices"}, "a 2D polygon: type, vertices (height is only for 3D prisms)");
    else
      check_map(n, path, {"type", "vertices", "height"}, "a 3D polygon prism: type, vertices, height");
    const Node vn = required(n, path, "vertices", "a list of [x, y] points");
    const std::string vpath = child(path, "vertices");
    if (!vn.IsSequence()) fail(vn, vpath, "expected a list of [x, y] points, got " + describe(vn));
    if (vn.size() < 3) fail(vn, vpath, "a polygon needs at least 3 vertices, got " + std::to_string(vn.size()));
    if (vn.size() > kMaxPolygonVertices)
      fail(vn, vpath, std::to_string(vn.size()) + " vertices exceed the limit of " + std::to_string(kMaxPolygonVertices) +
                          " per polygon");
    std::vector<Eigen::Vector2d> vs;
    for (std::size_t i = 0; i < vn.size(); ++i) {
      const Point v = vector(vn[i], item(vpath, i), 2, "[x, y]");
      vs.push_back(v.head<2>());
    }
    if (const auto crossing = crossing_edges(vs))
      fail(vn, vpath, "edges " + std::to_string(crossing->first) + " and " + std::to_string(crossing->second) +
                          " cross (a self-intersecting polygon, e.g. a bow-tie): list the vertices in order around "
                          "the boundary");
    if (dim_ == 2) return guarded([&] { return Shape::polygon(vs); });
    const Node hn = n["height"];
    if (!hn.IsDefined())
      fail(n, child(path, "height"), "missing required key: a polygon in 3D is a prism and needs height: [zmin, zmax]");
    const auto h = range(hn, child(path, "height"), "[zmin, zmax]");
    return guarded([&] { return Shape::prism(vs, h.first, h.second); });
  }
  fail(type_node, tpath, "unknown shape type " + in_quotes(type) + " (expected box, sphere, cylinder, polygon)");
}

template <class Node>
geometry::Aabb Parser<Node>::bounds(const Node& n, const std::string& path) const {
  const std::string shape = dim_ == 2 ? "[[xmin, xmax], [ymin, ymax]]" : "[[xmin, xmax], [ymin, ymax], [zmin, zmax]]";
  if (!n.IsSequence()) fail(n, path, "expected " + shape + ", got " + describe(n));
  if (static_cast<int>(n.size()) != dim_)
    fail(n, path,
         "expected " + std::to_string(dim_) + " [min, max] pairs (one per axis) for dimension " + std::to_string(dim_) +
             ", got " + std::to_string(n.size()));
  geometry::Aabb b;
  for (int i = 0; i < dim_; ++i) {
    const auto r = range(n[i], item(path, i), "[min, max]");
    const double least = std::max(kMinExtent, kMinRelativeExtent * std::max(std::abs(r.first), std::abs(r.second)));
    if (r.second - r.first < least)
      fail(n[i], item(path, i),
           "side " + num(r.second - r.first) + " is too short for its coordinates (at least " + num(least) +
               ": 1e-9 of their magnitude, and 1e-9)");
    b.min[i] = r.first;
    b.max[i] = r.second;
  }
  return b;
}

template <class Node>
PlannerOptions Parser<Node>::planner(const Node& n, const std::string& path) const {
  PlannerOptions o;
  if (n.IsNull()) return o;
  check_map(n, path,
            {"step", "iterations", "seed", "beta", "time_limit", "goal_bias", "rewire_factor", "suffix_weight", "relax",
             "certify", "bound_resolution", "bound_iterations", "suffix_trees", "prefix_time_share", "refine_goal_bias",
             "max_automaton_states"},
            "planner settings");
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string key = it->first.Scalar();
    const Node v = it->second;
    const std::string p = child(path, key);
    if (key == "relax") {
      o.relax = boolean(v, p);
    } else if (key == "certify") {
      o.certify = boolean(v, p);
    } else if (key == "seed") {
      const long long s = integer(v, p);
      if (s < 0) fail(v, p, "must be >= 0, got " + std::to_string(s));
      o.seed = static_cast<std::uint64_t>(s);
    } else if (v.IsNull() && (key == "beta" || key == "time_limit" || key == "bound_resolution" ||
                              key == "bound_iterations")) {
      continue;  // null: the option's absent value
    } else {
      planner_number(o, key, v, p);
    }
  }
  return o;
}

// Sets the numeric option `key` of `o` to `v`, checked against its planner_option_range.
template <class Node>
void Parser<Node>::planner_number(PlannerOptions& o, const std::string& key, const Node& v,
                            const std::string& p) const {
  const OptionRange& r = planner_option_range(key);
  if (r.integer) {
    const long long i = ranged_integer(v, p, r);
    if (key == "iterations") o.iterations = i;
    else if (key == "bound_iterations") o.bound_iterations = i;
    else if (key == "suffix_trees") o.suffix_trees = static_cast<int>(i);
    else if (key == "max_automaton_states") o.max_automaton_states = static_cast<int>(i);
    return;
  }
  const double x = ranged_number(v, p, r);
  if (key == "step") o.step = x;
  else if (key == "beta") o.beta = std::isinf(x) ? std::nullopt : std::optional<double>(x);  // inf: lexicographic
  else if (key == "time_limit") o.time_limit = x;
  else if (key == "goal_bias") o.goal_bias = x;
  else if (key == "rewire_factor") o.rewire_factor = x;
  else if (key == "suffix_weight") o.suffix_weight = x;
  else if (key == "bound_resolution") o.bound_resolution = x;
  else if (key == "prefix_time_share") o.prefix_time_share = x;
  else if (key == "refine_goal_bias") o.refine_goal_bias = x;
}

bool inside_bounds(const geometry::Aabb& box, const geometry::Aabb& bounds, int dim) {
  for (int i = 0; i < dim; ++i) {
    const double tol = 1e-9 * (bounds.max[i] - bounds.min[i]);
    if (box.min[i] < bounds.min[i] - tol || box.max[i] > bounds.max[i] + tol) return false;
  }
  return true;
}

// Deepest nesting of flow collections ([ and {) outside quotes and comments, counted without
// parsing: yaml-cpp recurses once per level and reports a deep document only as "bad file".
int flow_depth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_single = false, in_double = false, comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') comment = false;
    if (comment) continue;
    if (in_single) {
      in_single = c != '\'';
    } else if (in_double) {
      if (c == '\\') ++i;
      else in_double = c != '"';
    } else if (c == '#') {
      comment = true;
    } else if (c == '\'') {
      in_single = true;
    } else if (c == '"') {
      in_double = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

template <class Node>
Spec Parser<Node>::parse(const std::string& text) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw SpecError(file_, "", "syntax error: " + e.msg, e.mark.is_null() ? 0 : e.mark.line + 1,
                    e.mark.is_null() ? 0 : e.mark.column + 1);
  }
  if (docs.empty() || docs[0].IsNull()) throw SpecError(file_, "", "the file is empty (expected a mapping with dimension, bounds, start, task)");
  if (docs.size() > 1) fail(docs[1], "", "more than one YAML document (---) in the file");
  return spec(docs[0]);
}

template <class Node>
Spec Parser<Node>::spec(const Node& root) {
  check_map(root, "",
            {"description", "dimension", "bounds", "map", "robot", "start", "start_label", "obstacle_label",
             "obstacles", "regions", "task", "planner"},
            "the spec: dimension, bounds, start, task and optional keys");

  Spec spec;
  spec.source = file_;
  if (root["description"].IsDefined() && !root["description"].IsNull())
    spec.description = string(root["description"], "description");

  // dimension first: it decides the length of every point.
  {
    const Node n = required(root, "", "dimension", "the workspace dimension, 2 or 3");
    const long long d = integer(n, "dimension");
    if (d != 2 && d != 3) fail(n, "dimension", "must be 2 or 3, got " + std::to_string(d));
    dim_ = static_cast<int>(d);
  }
  auto& ws = spec.workspace;
  ws.dimension = dim_;
  // An occupancy grid map (map_server YAML + image): its occupied cells become box obstacles,
  // its extent the bounds unless the spec gives them.
  std::vector<geometry::Shape> map_obstacles;
  std::optional<geometry::Aabb> map_extent;
  if (const Node m = root["map"]; m.IsDefined() && !m.IsNull()) {
    const Node file = m.IsMap() ? m["file"] : m;
    if (m.IsMap()) check_map(m, "map", {"file", "unknown"}, "map: file, unknown");
    if (!file.IsDefined() || !file.IsScalar() || file.Scalar().empty())
      fail(m, "map", "expected the map's YAML file, or {file: ..., unknown: obstacle | free}");
    bool unknown_is_obstacle = true;
    if (m.IsMap() && m["unknown"].IsDefined()) {
      const Node u = m["unknown"];
      if (!u.IsScalar() || (u.Scalar() != "obstacle" && u.Scalar() != "free"))
        fail(u, "map.unknown", "expected obstacle or free");
      if (dim_ == 3) fail(u, "map.unknown", "a voxel map has no unknown cells");
      unknown_is_obstacle = u.Scalar() == "obstacle";
    }
    const std::string& name = file.Scalar();
    const auto slash = file_.rfind('/');
    const std::string path = name[0] == '/' || slash == std::string::npos ? name : file_.substr(0, slash + 1) + name;
    geometry::Aabb extent;
    if (dim_ == 2) {   // an occupancy grid (map_server)
      const OccupancyGrid grid = load_occupancy_map(path);
      map_obstacles = occupied_boxes(grid, unknown_is_obstacle);
      extent.min = geometry::Point(grid.origin_x, grid.origin_y, 0);
      extent.max = geometry::Point(grid.origin_x + grid.width * grid.resolution,
                                   grid.origin_y + grid.height * grid.resolution, 0);
    } else {           // a voxel grid (.npy)
      const VoxelGrid grid = load_voxel_map(path);
      map_obstacles = occupied_boxes(grid);
      extent.min = grid.origin;
      extent.max = grid.origin + grid.resolution * geometry::Point(grid.nx, grid.ny, grid.nz);
    }
    map_extent = extent;
  }
  if (map_extent && !root["bounds"].IsDefined())
    ws.bounds = *map_extent;
  else
    ws.bounds = bounds(required(root, "", "bounds", "one [min, max] pair per axis"), "bounds");
  required(root, "", "start", "coordinates or a region name");
  const Node task = required(root, "", "task", "the LTL formula");

  if (const Node r = root["robot"]; r.IsDefined() && !r.IsNull()) {
    check_map(r, "robot", {"radius"}, "robot settings: radius");
    if (const Node rr = r["radius"]; rr.IsDefined()) {
      const double v = number(rr, "robot.radius");
      if (v < 0) fail(rr, "robot.radius", "negative radius " + num(v));
      ws.robot_radius = v;
    }
  }

  if (const Node n = root["obstacle_label"]; n.IsDefined()) ws.obstacle_label = ap_name(n, "obstacle_label");

  if (const Node obs = root["obstacles"]; obs.IsDefined() && !obs.IsNull()) {
    if (!obs.IsSequence()) fail(obs, "obstacles", "expected a list of shapes, got " + describe(obs));
    for (std::size_t i = 0; i < obs.size(); ++i) ws.obstacles.push_back(shape(obs[i], item("obstacles", i)));
  }
  ws.obstacles.insert(ws.obstacles.end(), map_obstacles.begin(), map_obstacles.end());

  if (const Node regs = root["regions"]; regs.IsDefined() && !regs.IsNull()) {
    if (!regs.IsMap()) fail(regs, "regions", "expected a mapping from AP name to shape, got " + describe(regs));
    std::set<std::string> seen;
    for (auto it = regs.begin(); it != regs.end(); ++it) {
      const std::string name = it->first.IsScalar() ? it->first.Scalar() : std::string();
      const std::string p = child("regions", name);
      if (!valid_ap_name(name)) fail(it->first, p, "region name " + in_quotes(name) + " is not valid (" + kApRule + ")");
      if (!seen.insert(name).second) fail(it->first, p, "duplicate region name");
      if (name == ws.obstacle_label)
        fail(it->first, p, "region name " + in_quotes(name) + " is the obstacle label (rename one, or set obstacle_label)");
      Shape s = shape(it->second, p);
      const geometry::Aabb box = geometry::bounding_box(s);
      if (!inside_bounds(box, ws.bounds, dim_))
        fail(it->second, p,
             "region outside the bounds: its bounding box " + point_text(box.min, dim_) + " - " +
                 point_text(box.max, dim_) + " is not inside " + point_text(ws.bounds.min, dim_) + " - " +
                 point_text(ws.bounds.max, dim_));
      ws.regions.push_back(geometry::Region{name, std::move(s)});
    }
  }

  // start: coordinates, or a region name (its centre).
  const geometry::FclCollisionChecker checker(ws);
  {
    const Node n = root["start"];
    // A scalar is a region name unless it is an unquoted number or boolean.
    bool is_name = n.IsScalar() && !n.Scalar().empty();
    if (is_name && n.Tag() != "!") {
      double unused_d;
      bool unused_b;
      is_name = !detail::decode(n, unused_d) && !detail::decode(n, unused_b);
    }
    if (n.IsSequence()) {
      spec.start = point(n, "start");
    } else if (is_name) {
      const std::string name = n.Scalar();
      const geometry::Region* r = ws.find_region(name);
      if (!r) {
        std::vector<std::string> names;
        for (const auto& reg : ws.regions) names.push_back(reg.name);
        fail(n, "start",
             "unknown region " + in_quotes(name) + " (defined regions: " + (names.empty() ? "none" : join(names)) + ")");
      }
      spec.start = geometry::centre(r->shape);
      spec.start_region = name;
    } else {
      fail(n, "start", "expected coordinates " + std::string(dim_ == 2 ? "[x, y]" : "[x, y, z]") +
                           " or a region name, got " + describe(n));
    }
    const std::string what = spec.start_region ? "start (the centre " + point_text(spec.start, dim_) + " of region " +
                                                     in_quotes(*spec.start_region) + ")"
                                               : "start " + point_text(spec.start, dim_);
    if (!ws.in_bounds(spec.start))
      fail(n, "start", what + " is outside the bounds " + point_text(ws.bounds.min, dim_) + " - " +
                           point_text(ws.bounds.max, dim_));
    if (const auto hit = checker.colliding_obstacle(spec.start))
      fail(n, "start",
           what + " is in collision with obstacles[" + std::to_string(*hit) + "] (" +
               geometry::kind_name(ws.obstacles[*hit].kind) + ") for robot radius " + num(ws.robot_radius));
  }

  if (const Node n = root["start_label"]; n.IsDefined()) {
    StartLabel sl;
    const double shortest = (ws.bounds.max - ws.bounds.min).head(dim_).minCoeff();
    sl.radius = std::max(ws.robot_radius, kStartLabelRadiusFraction * shortest);
    if (n.IsMap()) check_map(n, "start_label", {"name", "radius"}, "start label: name, radius");
    // (A YAML::Node assignment would write into the tree: bind once.)
    const Node name_node = n.IsMap() ? required(n, "start_label", "name", "the AP bound to the start") : n;
    const std::string npath = n.IsMap() ? "start_label.name" : "start_label";
    if (n.IsMap()) {
      if (const Node rn = n["radius"]; rn.IsDefined()) {
        const double r = number(rn, "start_label.radius");
        if (r < 0) fail(rn, "start_label.radius", "negative radius " + num(r));
        if (r == 0) fail(rn, "start_label.radius", "radius must be positive, got 0");
        sl.radius = r;
      }
    } else if (!n.IsScalar()) {
      fail(n, "start_label", "expected an AP name or {name: ..., radius: ...}, got " + describe(n));
    }
    sl.name = ap_name(name_node, npath);
    if (ws.find_region(sl.name))
      fail(name_node, npath, in_quotes(sl.name) + " is already a region; start_label defines a new AP around the start");
    if (sl.name == ws.obstacle_label) fail(name_node, npath, in_quotes(sl.name) + " is the obstacle label");
    ws.regions.push_back(geometry::Region{sl.name, Shape::sphere(dim_, spec.start, sl.radius)});
    spec.start_label = sl;
  }

  if (ws.regions.size() + 1 > 64)
    fail(root["regions"], "regions",
         std::to_string(ws.regions.size()) + " regions and the obstacle label exceed the 64 APs of a label mask");

  spec.task = string(task, "task");
  if (spec.task.find_first_not_of(" \t\r\n") == std::string::npos) fail(task, "task", "empty formula");
  if (!task.Mark().is_null()) spec.task_line = task.Mark().line + 1, spec.task_column = task.Mark().column + 1;

  if (const Node p = root["planner"]; p.IsDefined()) spec.planner = planner(p, "planner");
  const double longest = (ws.bounds.max - ws.bounds.min).head(dim_).maxCoeff();
  if (!spec.planner.step) spec.planner.step = kAutoStepFraction * longest;
  if (*spec.planner.step < kMinStepFraction * longest)
    fail(root["planner"]["step"], "planner.step",
         num(*spec.planner.step) + " is below the limit " + num(kMinStepFraction * longest) +
             " (1e-6 of the longest side of the bounds)");
  return spec;
}

}  // namespace

SpecError::SpecError(std::string file, std::string key_path, std::string problem, int line, int column)
    : std::runtime_error(format_message(file, key_path, problem, line, column)),
      file_(std::move(file)),
      key_path_(std::move(key_path)),
      problem_(std::move(problem)),
      line_(line),
      column_(column) {}

bool operator==(const Spec& a, const Spec& b) {
  const auto& p = a.planner;
  const auto& q = b.planner;
  const bool same_start_label =
      a.start_label.has_value() == b.start_label.has_value() &&
      (!a.start_label || (a.start_label->name == b.start_label->name && a.start_label->radius == b.start_label->radius));
  return a.description == b.description && a.workspace == b.workspace && a.start == b.start &&
         a.start_region == b.start_region && same_start_label && a.task == b.task && p.step == q.step &&
         p.iterations == q.iterations && p.seed == q.seed && p.beta == q.beta && p.time_limit == q.time_limit &&
         p.goal_bias == q.goal_bias && p.rewire_factor == q.rewire_factor && p.suffix_weight == q.suffix_weight &&
         p.relax == q.relax && p.certify == q.certify && p.bound_resolution == q.bound_resolution &&
         p.bound_iterations == q.bound_iterations && p.suffix_trees == q.suffix_trees &&
         p.prefix_time_share == q.prefix_time_share && p.refine_goal_bias == q.refine_goal_bias &&
         p.max_automaton_states == q.max_automaton_states;
}

Spec parse_spec(const std::string& text, const std::string& source_name) {
  check_utf8(text, source_name);
  if (const int depth = flow_depth(text); depth > kMaxYamlDepth)
    throw SpecError(source_name, "", "lists and mappings nested " + std::to_string(depth) +
                                         " deep exceed the limit of " + std::to_string(kMaxYamlDepth) + " levels");
  // JSON text (as spec_to_json and json.dump write it) takes the fast path; anything else, and
  // text that only looks like JSON (YAML flow style, a syntax error), is read as YAML.
  if (!text.empty() && text[0] == '{')
    if (const auto doc = detail::read_json(text)) return Parser<detail::JsonNode>(source_name).spec(doc->root());
  return Parser<YAML::Node>(source_name).parse(text);
}

geometry::Shape parse_shape(const std::string& text, int dimension, const std::string& source_name) {
  if (dimension != 2 && dimension != 3) throw SpecError(source_name, "dimension", "must be 2 or 3");
  return Parser<YAML::Node>(source_name).parse_one_shape(text, dimension);
}

Spec load_spec(const std::string& path) { return parse_spec(read_input_file(path), path); }

std::string read_input_file(const std::string& path) {
  std::string text = read_input_bytes(path);
  check_utf8(text, path);
  return text;
}

std::string read_input_bytes(const std::string& path) {
  // A NUL inside the path would name the file of its prefix to the system ("x.yaml\0junk").
  if (const auto nul = path.find('\0'); nul != std::string::npos)
    throw SpecError(path.substr(0, nul) + "\\0" + path.substr(nul + 1), "", "the path contains a NUL character");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw SpecError(path, "", std::string("cannot read the file (") + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) throw SpecError(path, "", "is a directory, not a file");
  // Opening a FIFO blocks until a writer comes, which may be never.
  if (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode)) throw SpecError(path, "", "is a FIFO or a socket, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, "", std::string("cannot read the file (") + std::strerror(errno) + ")");
  // Read at most one byte more than the limit: a device such as /dev/zero never ends.
  std::string text;
  char buf[1 << 16];
  while (in && text.size() <= kMaxInputBytes) {
    in.read(buf, sizeof buf);
    text.append(buf, static_cast<std::size_t>(in.gcount()));
  }
  if (text.size() > kMaxInputBytes)
    throw SpecError(path, "", "larger than the limit of " + std::to_string(kMaxInputBytes >> 20) + " MiB of an input file");
  if (in.bad()) throw SpecError(path, "", std::string("cannot read the file (") + std::strerror(errno) + ")");
  return text;
}

void check_utf8(const std::string& text, const std::string& source) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= text.size();
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    if (ok && len > 1) {  // overlong forms, surrogates, > U+10FFFF
      std::uint32_t cp = c & (0x7F >> len);
      for (std::size_t k = 1; k < len; ++k) cp = cp << 6 | (static_cast<unsigned char>(text[i + k]) & 0x3F);
      ok = cp >= (len == 2 ? 0x80u : len == 3 ? 0x800u : 0x10000u) && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    }
    if (!ok) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      throw SpecError(source, "", std::string("not UTF-8 text: invalid byte ") + hex + " (save the file as UTF-8)", line,
                      column);
    }
    if (c == '\n') ++line, column = 1;
    else ++column;
    i += len;
  }
}

std::string formula_error_text(const std::string& formula, std::size_t column, const std::string& message) {
  // Unicode logic symbols people paste from papers, and the ASCII operator to write.
  static const std::vector<std::pair<std::string, std::string>> kAscii{
      {"\u2227", "&"},  {"\u2228", "|"},  {"\u00AC", "!"},   {"\u2192", "->"}, {"\u21D2", "->"},
      {"\u2194", "<->"}, {"\u21D4", "<->"}, {"\u25A1", "G"}, {"\u25FB", "G"},  {"\u25C7", "F"},
      {"\u25CA", "F"},  {"\u25CB", "X"},  {"\u25EF", "X"},   {"\u22A4", "true"}, {"\u22A5", "false"}};
  std::string text = "malformed formula at column " + std::to_string(column) + ": " + message;
  const std::size_t at = column > 0 ? column - 1 : 0;
  if (at < formula.size() && static_cast<unsigned char>(formula[at]) >= 0x80) {
    std::string hint = "; the formula must be ASCII (Spot or SPIN syntax: & | ! -> <-> G F X U R)";
    for (const auto& [symbol, ascii] : kAscii)
      if (formula.compare(at, symbol.size(), symbol) == 0) {
        hint = "; write " + ascii + " for " + symbol + " (the formula must be ASCII: & | ! -> <-> G F X U R)";
        break;
      }
    text += hint;
  }
  // A long formula is shown as the window around the column, so the caret stays on screen (a
  // 10,000-operator formula echoed whole, with a 4,000-space caret line, hid the message).
  constexpr std::size_t kBefore = 60, kAfter = 20;
  if (formula.size() <= kBefore + kAfter + 1) return text + "\n  " + formula + "\n  " + std::string(at, ' ') + "^";
  const std::size_t first = at > kBefore ? at - kBefore : 0;
  const std::size_t last = std::min(formula.size(), at + kAfter + 1);
  const std::string head = first > 0 ? "..." : "";
  const std::string tail = last < formula.size() ? "..." : "";
  return text + "\n  " + head + formula.substr(first, last - first) + tail + "\n  " +
         std::string(head.size() + (at - first), ' ') + "^";
}

std::string world_fingerprint(const Spec& spec) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(spec_to_json(spec, -1));
  for (const char* key : {"description", "robot", "task", "planner"}) j.erase(key);
  const std::string canonical = j.dump();
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
  for (const unsigned char c : canonical) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

void check_planner_options(const Spec& spec) {
  const PlannerOptions& o = spec.planner;
  auto bad = [](const std::string& m) { throw std::invalid_argument("planner option " + m); };
  for (const OptionRange& r : planner_option_ranges())
    if (const auto v = r.value(o); v && !within(r, *v))
      bad(std::string(r.key) + " must be " + range_text(r) + ", got " + value_text(r, *v));
  const int d = spec.workspace.dimension;
  const double least = kMinStepFraction * (spec.workspace.bounds.max - spec.workspace.bounds.min).head(d).maxCoeff();
  if (o.step && *o.step < least)
    bad("step " + num(*o.step) + " is below the limit " + num(least) + " (1e-6 of the longest side of the bounds)");
}

void check_task_aps(const Spec& spec, const std::vector<std::string>& aps_used) {
  const std::vector<std::string> defined = spec.defined_aps();
  std::vector<std::string> unknown;
  for (const auto& ap : aps_used)
    if (std::find(defined.begin(), defined.end(), ap) == defined.end() &&
        std::find(unknown.begin(), unknown.end(), ap) == unknown.end())
      unknown.push_back(ap);
  if (unknown.empty()) return;
  std::vector<std::string> q;
  for (const auto& u : unknown) q.push_back(in_quotes(u));
  const std::string problem = (unknown.size() == 1 ? "atomic proposition " : "atomic propositions ") + join(q) +
                              (unknown.size() == 1 ? " is" : " are") +
                              " used in the task but not defined (defined: " + join(defined) +
                              "; define it as a region, or bind it to the start with start_label)";
  throw SpecError(spec.source, "task", problem, spec.task_line, spec.task_column);
}

}  // namespace mvltl::spec
