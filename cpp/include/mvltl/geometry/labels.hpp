// The labelling function L_X : X -> 2^AP of the paper (Def. 1) and its extension to
// straight segments (the labels a robot passes through between two tree nodes:
// labels along an edge count).
//
// Semantics. Labels use the robot centre only (the robot radius matters for collision
// only). A region's AP holds where the centre is inside the region's closed shape; the
// workspace's obstacle label holds where the centre is inside (the uninflated shape of) any
// obstacle. Regions may overlap: the label is the set of all of them. Labels are bit masks
// over a caller-given AP order (bit i <-> aps[i]; at most 64 APs), the representation the
// automata module's guards use (DESIGN.md, "Guards and violation cost").
//
// Label traces are exact: the breakpoints are the end points of the segment-shape
// intersection intervals (geometry/shape.hpp: segment_interval), not samples.
#pragma once

#include "mvltl/geometry/box_tree.hpp"
#include "mvltl/geometry/workspace.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mvltl::geometry {

/// The label `mask` holds for the segment parameters t in [t_begin, t_end]
/// (t_begin == t_end: an instant, e.g. an end point on a region's boundary).
struct LabelSpan {
  double t_begin = 0.0;
  double t_end = 0.0;
  std::uint64_t mask = 0;
};

/// The distinct labels met along a -> b, in order. Invariants: not empty;
/// front().t_begin == 0, back().t_end == 1, each span starts where the previous ends;
/// consecutive masks differ; front().mask == mask(a) and back().mask == mask(b).
using LabelTrace = std::vector<LabelSpan>;

/// Where one labelled shape is met along a segment: AP index `ap` holds on `interval`.
struct ApInterval {
  std::size_t ap = 0;
  Interval interval;
};

/// Precomputed labelling over a fixed AP order: the planner's hot path. Immutable after
/// construction, thread safe. A query tests the bounding boxes of the labelled shapes (all of
/// them up to kIndexFrom shapes; beyond, those a BoxTree finds near the query: O(log n + k)),
/// then the exact test; a trace is O(k log k) more for k shapes met.
class Labeler {
 public:
  /// `aps`: the AP order of the masks. Names the workspace does not define never hold
  /// (checking that a task only uses defined APs is spec::check_task_aps's job). Throws
  /// std::invalid_argument for more than 64 APs or a repeated name.
  Labeler(const Workspace& workspace, std::vector<std::string> aps);

  const std::vector<std::string>& aps() const { return aps_; }
  int dimension() const { return dimension_; }

  /// L_X(p) as a mask.
  std::uint64_t mask(const Point& p) const;

  /// The AP names of the set bits of `mask`, in AP order.
  std::vector<std::string> names(std::uint64_t mask) const;

  /// The label trace of the straight segment a -> b. With keep_instants == false (the
  /// default), zero-length labels strictly inside the segment (a tangent touch of a
  /// region, or the single shared boundary point where one region ends and an adjacent one
  /// begins) are dropped: a monitor of a sampled motion sees them with probability 0.
  /// The end spans (the labels of a and b) are always kept.
  LabelTrace trace(const Point& a, const Point& b, bool keep_instants = false) const;

  /// Every labelled shape the segment meets, with its closed parameter interval (several
  /// entries for one AP when several shapes carry it, e.g. the obstacle label).
  std::vector<ApInterval> intervals(const Point& a, const Point& b) const;

 private:
  struct Item {
    Shape shape;
    Aabb box;
    std::uint64_t bit = 0;
    std::size_t ap = 0;
  };
  static constexpr std::size_t kIndexFrom = 32;  // fewer shapes: a linear scan is as fast
  int dimension_ = 2;
  std::vector<std::string> aps_;
  std::vector<Item> items_;  // only shapes whose AP is in aps_
  BoxTree index_;            // over items_' boxes, when there are more than kIndexFrom
};

/// L_X(p) as names: the regions containing p in workspace order, then the obstacle label
/// if p is inside an obstacle.
std::vector<std::string> label_of(const Workspace& workspace, const Point& p);

/// L_X(p) as a mask over `aps` (builds a Labeler: prefer one Labeler for many queries).
std::uint64_t label_mask(const Workspace& workspace, const Point& p, const std::vector<std::string>& aps);

/// The label trace of a -> b over `aps` (see Labeler::trace).
LabelTrace label_trace(const Workspace& workspace, const Point& a, const Point& b,
                       const std::vector<std::string>& aps, bool keep_instants = false);

}  // namespace mvltl::geometry
