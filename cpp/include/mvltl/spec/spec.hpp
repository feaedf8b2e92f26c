// The workspace + task file (DESIGN.md, "Workspace + task"; docs/spec_format.md is the
// full reference): one loader and validator for YAML and JSON, used by `mvplan` and, through
// the bindings, by Python.
//
// Every problem in a file is a SpecError whose message names the file, the key path and
// what is wrong, e.g.
//   car.yaml: obstacles[2].type: unknown shape type "cube" (expected box, sphere, cylinder, polygon) (line 7, column 11)
// Nothing is defaulted silently: unknown keys are errors, and each optional key has one
// documented default (in-class initialisers below).
#pragma once

#include "mvltl/geometry/workspace.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvltl::spec {

/// A problem in a spec. what() is "FILE: KEY.PATH: PROBLEM (line L, column C)"; the parts
/// are also available alone. line/column are 1-based, 0 when unknown.
class SpecError : public std::runtime_error {
 public:
  SpecError(std::string file, std::string key_path, std::string problem, int line = 0, int column = 0);

  const std::string& file() const { return file_; }
  const std::string& key_path() const { return key_path_; }  ///< e.g. "obstacles[2].type"; may be empty
  const std::string& problem() const { return problem_; }
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  std::string file_, key_path_, problem_;
  int line_ = 0, column_ = 0;
};

/// Planner settings of the `planner:` key. Same snake_case names in C++, YAML and Python.
struct PlannerOptions {
  /// Steering step eta (workspace units). Absent in the file: kAutoStepFraction x the
  /// longest side of the bounds, filled in by parse_spec (so a loaded Spec always has it).
  std::optional<double> step;
  /// Iteration budget of the prefix/suffix trees.
  std::int64_t iterations = 5000;
  /// Seed of the planner's random generator (same seed, same plan).
  std::uint64_t seed = 0;
  /// Weight of the violation cost in w_P = length + beta * violation (Sec. IV-B). Absent
  /// (or null, or .inf): lexicographic, violation first then length (the beta -> inf limit).
  std::optional<double> beta;
  /// Wall-clock limit in seconds; absent (or null): none, the iteration budget decides.
  std::optional<double> time_limit;
  /// Probability of a sample biased toward automaton progress (TL-RRT*'s p = 0.9);
  /// 0 gives unbiased sampling.
  double goal_bias = 0.9;
  /// Near radius = rewire_factor * gamma* (log n / n)^(1/d), capped by step (RRT*).
  double rewire_factor = 1.1;
  /// Weight of the suffix in the lasso objective prefix + suffix_weight * suffix.
  double suffix_weight = 1.0;
  /// false: the standard, feasible-only product (what `--no-relax` selects).
  bool relax = true;

  // The violation certificate and the search's schedule (docs/planner.md).
  /// Compute the violation lower bound and the roadmap witness before growing the trees.
  bool certify = true;
  /// Side of the smallest cells of the certificate's decomposition; absent: the longest side
  /// of the bounds / 1024.
  std::optional<double> bound_resolution;
  /// Iterations spent beyond `iterations` while the best plan is above its lower bound;
  /// absent: as many as `iterations`.
  std::optional<std::int64_t> bound_iterations;
  /// Suffix trees grown at once, from the best accepting prefix nodes.
  int suffix_trees = 2;
  /// Share of a time limit that the prefix tree gets before the suffix trees start.
  double prefix_time_share = 1.0 / 3.0;
  /// goal_bias of the prefix tree once the suffix trees grow (it then only shortens paths).
  double refine_goal_bias = 0.1;
  /// Size budget: planning stops with planning::PlannerLimit before any tree is
  /// grown when the automaton, or its state-based form, has more states; 0: no limit. The
  /// same default as the translator's TranslateOptions::max_states.
  int max_automaton_states = 20000;
};

/// See PlannerOptions::step.
inline constexpr double kAutoStepFraction = 0.1;

// ---- Input limits (docs/spec_format.md, "Limits"): hostile input ends in a SpecError
// naming the limit, never in a crash, a hang or runaway memory.

/// Largest magnitude of any number of a spec (coordinates, radii, heights, planner
/// numbers): the planner squares and multiplies them, and 1e9 keeps every such product
/// far from overflow (coordinates around 1e155 would overflow the planner's arithmetic).
inline constexpr double kMaxMagnitude = 1e9;
/// The most planner iterations (iterations, bound_iterations): a billion run for days; more is
/// a typo, not a budget (`iterations: 1e10` ran until killed).
inline constexpr long long kMaxIterations = 1'000'000'000;
/// Each side of the bounds must be at least this fraction of the magnitude of its
/// coordinates (and at least kMinExtent): below that, double precision cannot tell the
/// points of the workspace apart.
inline constexpr double kMinRelativeExtent = 1e-9;
inline constexpr double kMinExtent = 1e-9;
/// planner.step must be at least this fraction of the longest side of the bounds.
inline constexpr double kMinStepFraction = 1e-6;
/// Most vertices of one polygon (the loader checks that no two edges cross, O(n^2)).
inline constexpr std::size_t kMaxPolygonVertices = 10000;
/// Largest spec, HOA or plan file read (bytes): more is not a spec (`/dev/zero`).
inline constexpr std::size_t kMaxInputBytes = std::size_t{16} << 20;
/// Deepest nesting of YAML lists and mappings (a spec needs 4).
inline constexpr int kMaxYamlDepth = 64;


/// `start_label` binds an AP to a ball (disc in 2D) around the start point.
struct StartLabel {
  std::string name;
  double radius = 0.0;
};

/// Default radius of the start label's ball: this fraction of the shortest side of the
/// bounds, but at least the robot radius.
inline constexpr double kStartLabelRadiusFraction = 0.05;

struct Spec {
  std::string source;       ///< file name used in messages ("<string>" for text)
  std::string description;  ///< free text (`description:`), may be empty
  geometry::Workspace workspace;
  geometry::Point start = geometry::Point::Zero();  ///< z = 0 in 2D
  std::optional<std::string> start_region;           ///< set when `start:` named a region
  /// Set when `start_label:` is given; its ball is then the LAST entry of
  /// workspace.regions (so labelling needs nothing special).
  std::optional<StartLabel> start_label;
  std::string task;            ///< the LTL formula as written (parsed by the ltl module)
  int task_line = 0;           ///< 1-based position of the task's value in the file, 0 unknown
  int task_column = 0;
  PlannerOptions planner;

  /// The APs the workspace defines: regions (with the start label) then the obstacle label.
  std::vector<std::string> defined_aps() const { return workspace.ap_names(); }
};

/// Content equality (ignores source and task position).
bool operator==(const Spec& a, const Spec& b);
inline bool operator!=(const Spec& a, const Spec& b) { return !(a == b); }

/// The text of an input file (spec, HOA automaton, plan): throws SpecError(path, "", problem)
/// for a missing or unreadable file, a directory, more than kMaxInputBytes (read stops
/// there: `/dev/zero` does not hang) and text that is not UTF-8 (naming the line and column
/// of the first bad byte).
std::string read_input_file(const std::string& path);
/// One shape in the spec schema (YAML or JSON text of a mapping: box, sphere, cylinder or
/// polygon), validated as a spec's shapes are. Throws SpecError naming `source_name`.
geometry::Shape parse_shape(const std::string& text, int dimension, const std::string& source_name = "<shape>");

/// The same checks and size limit, for a binary file (an image): no UTF-8 check.
std::string read_input_bytes(const std::string& path);

/// Throws SpecError(source, "", ...) naming the line and column of the first byte of `text`
/// that is not UTF-8.
void check_utf8(const std::string& text, const std::string& source);

/// "malformed formula at column C: MESSAGE" and, when the formula has a non-ASCII character
/// there, a hint for the ASCII operator (e.g. \u2227 -> &), then the formula and a caret line:
/// what both CLIs print after "FILE: task: " or "--task: ".
std::string formula_error_text(const std::string& formula, std::size_t column, const std::string& message);

/// A fingerprint of the world the spec describes: dimension, bounds, obstacles, regions,
/// obstacle label, start and start label (not the task, the robot radius, the planner
/// settings or the description). 16 hex digits (FNV-1a 64 of the canonical JSON of those
/// keys); plans record it (docs/formats.md, "provenance") and consumers compare it.
std::string world_fingerprint(const Spec& spec);

/// Throws std::invalid_argument naming the option ("planner option beta must be positive ...")
/// when spec.planner breaks its range of planner_option_ranges() (option_ranges.hpp) or a
/// limit above (step against the bounds). parse_spec checks every key it reads against the
/// same ranges; planning::solve calls this on the options with a request's overrides.
void check_planner_options(const Spec& spec);

/// Reads and validates a spec file (YAML, or JSON: a JSON document is valid YAML and the
/// same schema applies). Throws SpecError, also for an unreadable file.
Spec load_spec(const std::string& path);

/// Same for text; `source_name` is used in messages.
Spec parse_spec(const std::string& text, const std::string& source_name = "<string>");

/// Throws SpecError (key path "task") naming every AP in `aps_used` that the spec does not
/// define, and listing the defined ones. Call it with the APs of the parsed task formula.
void check_task_aps(const Spec& spec, const std::vector<std::string>& aps_used);

/// The spec as normalised JSON in the input schema: every default written out, polygons
/// counter-clockwise, `start` as written (coordinates or region name), the start label as
/// {name, radius} and not among `regions`. parse_spec(spec_to_json(s)) == s.
std::string spec_to_json(const Spec& spec, int indent = 2);

}  // namespace mvltl::spec
