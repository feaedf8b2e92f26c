// BoxTree (see box_tree.hpp).
#include "mvltl/geometry/box_tree.hpp"

#include <algorithm>
#include <numeric>

namespace mvltl::geometry {
namespace {

constexpr std::size_t kLeafSize = 8;
constexpr int kMaxDepth = 40;  // < the query stack's 64 entries (a node pushes at most 2)

}  // namespace

BoxTree::BoxTree(const std::vector<Aabb>& boxes, int dimension) : dimension_(dimension) {
  if (boxes.empty()) return;
  ids_.resize(boxes.size());
  std::iota(ids_.begin(), ids_.end(), std::size_t{0});
  boxes_ = boxes;
  nodes_.reserve(2 * (boxes.size() / kLeafSize + 1));
  nodes_.emplace_back();
  build(0, 0, boxes.size(), 0);
}

void BoxTree::build(std::size_t node, std::size_t begin, std::size_t end, int depth) {
  Aabb box = boxes_[begin];
  for (std::size_t k = begin + 1; k < end; ++k) {
    box.min = box.min.cwiseMin(boxes_[k].min);
    box.max = box.max.cwiseMax(boxes_[k].max);
  }
  nodes_[node].box = box;
  if (end - begin <= kLeafSize || depth >= kMaxDepth) {
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
    return;
  }
  // Split at the median centre along the longest axis of the box (items reordered in place).
  int axis = 0;
  for (int i = 1; i < dimension_; ++i)
    if (box.max[i] - box.min[i] > box.max[axis] - box.min[axis]) axis = i;
  std::vector<std::size_t> order(end - begin);
  std::iota(order.begin(), order.end(), begin);
  const std::size_t mid = (end - begin) / 2;
  std::nth_element(order.begin(), order.begin() + static_cast<long>(mid), order.end(),
                   [&](std::size_t a, std::size_t b) {
                     return boxes_[a].min[axis] + boxes_[a].max[axis] < boxes_[b].min[axis] + boxes_[b].max[axis];
                   });
  std::vector<Aabb> boxes(order.size());
  std::vector<std::size_t> ids(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) boxes[k] = boxes_[order[k]], ids[k] = ids_[order[k]];
  std::copy(boxes.begin(), boxes.end(), boxes_.begin() + static_cast<long>(begin));
  std::copy(ids.begin(), ids.end(), ids_.begin() + static_cast<long>(begin));
  const std::size_t children = nodes_.size();
  nodes_.emplace_back();
  nodes_.emplace_back();
  nodes_[node].first = children;
  nodes_[node].count = 0;
  build(children, begin, begin + mid, depth + 1);
  build(children + 1, begin + mid, end, depth + 1);
}

}  // namespace mvltl::geometry
