// A static bounding-volume hierarchy over axis-aligned boxes: which of n boxes contain a point,
// or overlap a query box, in O(log n + hits) instead of O(n). Built once (median splits on the
// longest axis of the boxes' centres), immutable, thread safe. The labeller indexes its shapes
// with it: a world of 20 000 small obstacles spent 85 % of its planning time testing every
// obstacle's box for every label query.
#pragma once
#include <cstddef>
#include <vector>

#include "mvltl/geometry/shape.hpp"

namespace mvltl::geometry {

class BoxTree {
 public:
  BoxTree() = default;
  /// Indexes `boxes` (their order is the item ids the queries report); `dimension` 2 or 3
  /// (a 2D box's z is ignored).
  BoxTree(const std::vector<Aabb>& boxes, int dimension);

  /// Calls `visit(id)` for every box that overlaps `query` (closed boxes), each once, in tree
  /// order (sort the ids where the order matters).
  template <class Visit>
  void overlapping(const Aabb& query, Visit&& visit) const {
    search([&](const Aabb& box) { return overlaps(box, query); },
           [&](std::size_t id) { visit(id); return false; }, false);
  }
  /// Calls `visit(id)` for the boxes that overlap `query` until it returns true; returns
  /// whether it did. Cheap when an early box answers (the cell decomposition asks "is any
  /// obstacle near this large cell?" of a world of 10^5 boxes).
  template <class Visit>
  bool any_overlapping(const Aabb& query, Visit&& visit) const {
    return search([&](const Aabb& box) { return overlaps(box, query); }, visit, true);
  }
  /// Calls `visit(id)` for every box that contains `query` (closed boxes), each once: a node
  /// whose box does not contain it is skipped whole, so this visits O(log n + hits) nodes.
  template <class Visit>
  void containing(const Aabb& query, Visit&& visit) const {
    search([&](const Aabb& box) { return contains(box, query); },
           [&](std::size_t id) { visit(id); return false; }, false);
  }
  std::size_t size() const { return ids_.size(); }

 private:
  struct Node {
    Aabb box;
    std::size_t first = 0;  // leaf: first item; inner: first child (the second is first + 1)
    std::size_t count = 0;  // items of a leaf; 0: an inner node
  };
  bool overlaps(const Aabb& a, const Aabb& b) const {
    for (int i = 0; i < dimension_; ++i)
      if (a.max[i] < b.min[i] || a.min[i] > b.max[i]) return false;
    return true;
  }
  bool contains(const Aabb& outer, const Aabb& inner) const {
    for (int i = 0; i < dimension_; ++i)
      if (inner.min[i] < outer.min[i] || inner.max[i] > outer.max[i]) return false;
    return true;
  }
  void build(std::size_t node, std::size_t begin, std::size_t end, int depth);
  /// Depth first through the nodes whose box passes `keep`, calling `visit(id)` for each item
  /// whose box passes it, until `visit` returns true (then true). `first_child_first`: the
  /// first child's subtree before the second's (else the second's first).
  template <class Keep, class Visit>
  bool search(Keep&& keep, Visit&& visit, bool first_child_first) const {
    if (nodes_.empty()) return false;
    std::size_t stack[64];
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!keep(n.box)) continue;
      if (n.count > 0) {
        for (std::size_t k = n.first; k < n.first + n.count; ++k)
          if (keep(boxes_[k]) && visit(ids_[k])) return true;
      } else {
        stack[top++] = first_child_first ? n.first + 1 : n.first;
        stack[top++] = first_child_first ? n.first : n.first + 1;
      }
    }
    return false;
  }

  int dimension_ = 2;
  std::vector<Node> nodes_;
  std::vector<Aabb> boxes_;     // in tree order
  std::vector<std::size_t> ids_;  // the caller's index of each box in tree order
};

}  // namespace mvltl::geometry
