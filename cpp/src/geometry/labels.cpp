#include "mvltl/geometry/labels.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace mvltl::geometry {
namespace {

bool overlaps(const Aabb& q, const Aabb& o, int dimension) {
  for (int i = 0; i < dimension; ++i)
    if (q.max[i] < o.min[i] || q.min[i] > o.max[i]) return false;
  return true;
}

}  // namespace

Labeler::Labeler(const Workspace& ws, std::vector<std::string> aps) : dimension_(ws.dimension), aps_(std::move(aps)) {
  if (aps_.size() > 64) throw std::invalid_argument("at most 64 atomic propositions fit a label mask");
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < aps_.size(); ++i)
    if (!index.emplace(aps_[i], i).second)
      throw std::invalid_argument("atomic proposition \"" + aps_[i] + "\" is listed twice");
  auto add = [&](const std::string& name, const Shape& shape) {
    const auto it = index.find(name);
    if (it == index.end()) return;
    items_.push_back(Item{shape, bounding_box(shape), std::uint64_t{1} << it->second, it->second});
  };
  for (const auto& r : ws.regions) add(r.name, r.shape);
  for (const auto& o : ws.obstacles) add(ws.obstacle_label, o);
  if (items_.size() > kIndexFrom) {
    std::vector<Aabb> boxes;
    boxes.reserve(items_.size());
    for (const auto& it : items_) boxes.push_back(it.box);
    index_ = BoxTree(boxes, dimension_);
  }
}

std::uint64_t Labeler::mask(const Point& p) const {
  std::uint64_t m = 0;
  if (index_.size() > 0) {
    index_.overlapping(Aabb{p, p}, [&](std::size_t k) {
      const Item& it = items_[k];
      if ((m & it.bit) == 0 && contains(it.shape, p)) m |= it.bit;
    });
    return m;
  }
  for (const auto& it : items_)
    if ((m & it.bit) == 0 && overlaps(Aabb{p, p}, it.box, dimension_) && contains(it.shape, p)) m |= it.bit;
  return m;
}

std::vector<std::string> Labeler::names(std::uint64_t mask) const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < aps_.size(); ++i)
    if (mask & (std::uint64_t{1} << i)) out.push_back(aps_[i]);
  return out;
}

std::vector<ApInterval> Labeler::intervals(const Point& a, const Point& b) const {
  std::vector<ApInterval> out;
  const Aabb q{a.cwiseMin(b), a.cwiseMax(b)};
  if (index_.size() > 0) {
    std::vector<std::size_t> met;
    index_.overlapping(q, [&](std::size_t k) { met.push_back(k); });
    std::sort(met.begin(), met.end());  // the shapes' order, as without the index
    for (const std::size_t k : met)
      if (const auto iv = segment_interval(items_[k].shape, a, b)) out.push_back(ApInterval{items_[k].ap, *iv});
    return out;
  }
  for (const auto& it : items_)
    if (overlaps(q, it.box, dimension_))
      if (const auto iv = segment_interval(it.shape, a, b)) out.push_back(ApInterval{it.ap, *iv});
  return out;
}

LabelTrace Labeler::trace(const Point& a, const Point& b, bool keep_instants) const {
  const std::uint64_t mask_a = mask(a), mask_b = mask(b);
  bool same_point = true;
  for (int i = 0; i < dimension_; ++i) same_point = same_point && a[i] == b[i];
  if (same_point) return {LabelSpan{0.0, 1.0, mask_a}};

  const std::vector<ApInterval> hits = intervals(a, b);
  // Breakpoints strictly inside (0, 1); the pieces between consecutive ones have one label.
  std::vector<double> cuts{0.0};
  for (const auto& h : hits)
    for (double t : {h.interval.t0, h.interval.t1})
      if (t > 0.0 && t < 1.0) cuts.push_back(t);
  cuts.push_back(1.0);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  // Interval membership decides the pieces: each interval's ends are cuts (or 0, 1), so an
  // interval covers an open piece entirely or not at all, with exact comparisons.
  auto covering = [&](double lo, double hi) {
    std::uint64_t m = 0;
    for (const auto& h : hits)
      if (h.interval.t0 <= lo && h.interval.t1 >= hi) m |= std::uint64_t{1} << h.ap;
    return m;
  };

  LabelTrace out;
  auto push = [&](double t0, double t1, std::uint64_t m) {
    if (!out.empty() && out.back().mask == m) {
      out.back().t_end = t1;
      return;
    }
    if (!out.empty()) out.back().t_end = t0;
    out.push_back(LabelSpan{t0, t1, m});
  };
  push(0.0, 0.0, mask_a);  // the end points take their point labels (they are tree nodes)
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    if (k > 0) {
      const std::uint64_t at = covering(cuts[k], cuts[k]);
      // Keep an interior instant only when asked and only when it differs from both sides.
      const std::uint64_t next = covering(cuts[k], cuts[k + 1]);
      if (keep_instants && at != out.back().mask && at != next) push(cuts[k], cuts[k], at);
    }
    push(cuts[k], cuts[k + 1], covering(cuts[k], cuts[k + 1]));
  }
  push(1.0, 1.0, mask_b);
  return out;
}

std::vector<std::string> label_of(const Workspace& ws, const Point& p) {
  std::vector<std::string> out;
  for (const auto& r : ws.regions)
    if (contains(r.shape, p)) out.push_back(r.name);
  for (const auto& o : ws.obstacles)
    if (contains(o, p)) {
      out.push_back(ws.obstacle_label);
      break;
    }
  return out;
}

std::uint64_t label_mask(const Workspace& ws, const Point& p, const std::vector<std::string>& aps) {
  return Labeler(ws, aps).mask(p);
}

LabelTrace label_trace(const Workspace& ws, const Point& a, const Point& b, const std::vector<std::string>& aps,
                       bool keep_instants) {
  return Labeler(ws, aps).trace(a, b, keep_instants);
}

}  // namespace mvltl::geometry
