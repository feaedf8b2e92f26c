// Optimal decomposition of a lasso plan into reach-avoid segments (paper Sec. IV-B, eq. 4-5).
//
// Reading of the path (the planner's semantics): a node (x, q) is "the robot at x, the
// automaton in q, about to read L(x)". The edge node[i] -> node[i+1] reads L(x_i) taking
// q_i -> q_{i+1}, then the intermediate labels of the segment x_i -> x_{i+1} staying in
// q_{i+1}. So the automaton is in q_{i+1} while the robot moves x_i -> x_{i+1}.
//
// Segments. A run is a maximal sequence of consecutive nodes with the same q. The segment
// of the run i..j is the motion spent in q: waypoints x_{i-1} (the previous destination,
// where the automaton entered q; absent for the first node of the prefix), x_i, ..., x_j.
// Its destination is x_j, where L(x_j) is read to take q -> q_next = q_{j+1}; goal_label
// is L(x_j). Hence segments chain: segments[k].q_next == segments[k+1].q, and the last
// waypoint of one is the first of the next.
//
// Prefix and suffix. The prefix's nodes p_0..p_{n-1} are cut into runs; its last node is
// the junction s_0 == p_{n-1}, and the node after it is s_1 (so the last prefix segment's
// q_next is q(s_1), the state the first suffix edge enters; equal to q when the junction
// is not a state change). The suffix's runs are those of s_1..s_{m-1} (s_0 is the junction,
// already reached), the first waypoint is x(s_0), and the node after s_{m-1} (== s_0) is s_1
// again: the last suffix segment's q_next is the first suffix segment's q (the cycle).
// A trivial suffix (one node, or a cycle of zero length) gives no suffix segment: the robot
// stays at the prefix's destination.
//
// Zero-length segments (a transition taken in place: the planner's edge (x, q) -> (x, q'))
// are merged into the next segment of the same part, which keeps the first one's q (the
// chain is kept); a trailing zero-length segment is merged into the previous one of its
// part, which takes its q_next. A part whose segments all have zero length has none.
//
// Violation. A step whose q != q_next is the transition read at x_edge: it belongs to the
// segment holding node[edge] (that transition is the segment's closing one). A step with
// q == q_next is a self-loop read during the motion of the edge: it belongs to the segment
// holding node[edge + 1]. The suffix's junction node s_0 belongs to the last suffix segment
// (s_0 == s_{m-1}). Steps of a part with no segment go to the nearest segment of the other
// part (prefix steps to the first suffix segment, suffix steps to the last prefix segment),
// or stay unassigned (segment = -1) when there is no segment at all. Otherwise the
// violations of a part's segments sum to the part's violation.
#include "mvltl/planning/decompose.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvltl::planning {
namespace {

constexpr double kZeroLength = 1e-12;

struct RawSegment {
  Segment seg;
  std::vector<int> nodes;  // node indices (into the part) owned by the segment
};

double polyline_length(const std::vector<Point>& pts) {
  double len = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) len += (pts[i] - pts[i - 1]).norm();
  return len;
}

void push_point(std::vector<Point>& pts, const Point& p) {
  if (pts.empty() || (pts.back() - p).norm() > 0.0) pts.push_back(p);
}

std::string goal_text(std::uint64_t label, const std::vector<std::string>& aps) {
  std::string out;
  for (std::size_t i = 0; i < aps.size() && i < 64; ++i) {
    if (!(label >> i & 1u)) continue;
    if (!out.empty()) out += " & ";
    out += aps[i];
  }
  return out;
}

// Runs of nodes[first..last] (inclusive), with `before` the index of the node preceding
// `first` (-1: none) and `after_q` the state after the last node.
std::vector<RawSegment> cut_runs(const std::vector<PathNode>& nodes, int first, int last, int before, int after_q,
                                 const std::string& part) {
  std::vector<RawSegment> out;
  int i = first;
  while (i <= last) {
    int j = i;
    while (j + 1 <= last && nodes[static_cast<std::size_t>(j + 1)].q == nodes[static_cast<std::size_t>(i)].q) ++j;
    RawSegment r;
    r.seg.part = part;
    r.seg.q = nodes[static_cast<std::size_t>(i)].q;
    r.seg.q_next = j + 1 <= last ? nodes[static_cast<std::size_t>(j + 1)].q : after_q;
    const int prev = i == first ? before : i - 1;
    if (prev >= 0) push_point(r.seg.waypoints, nodes[static_cast<std::size_t>(prev)].x);
    for (int k = i; k <= j; ++k) {
      push_point(r.seg.waypoints, nodes[static_cast<std::size_t>(k)].x);
      r.nodes.push_back(k);
    }
    r.seg.goal_label = nodes[static_cast<std::size_t>(j)].label;
    out.push_back(std::move(r));
    i = j + 1;
  }
  return out;
}

// Merges zero-length segments away (see the file comment). Returns nothing when every
// segment has zero length.
std::vector<RawSegment> merge_zero_length(std::vector<RawSegment> raw) {
  std::vector<RawSegment> out;
  std::vector<RawSegment> pending;  // zero-length segments waiting for the next real one
  for (auto& r : raw) {
    if (polyline_length(r.seg.waypoints) <= kZeroLength) {
      pending.push_back(std::move(r));
      continue;
    }
    if (!pending.empty()) {
      std::vector<Point> pts;
      for (const auto& z : pending) {
        for (const auto& p : z.seg.waypoints) push_point(pts, p);
        r.nodes.insert(r.nodes.end(), z.nodes.begin(), z.nodes.end());
      }
      for (const auto& p : r.seg.waypoints) push_point(pts, p);
      r.seg.waypoints = std::move(pts);
      r.seg.q = pending.front().seg.q;
      pending.clear();
    }
    out.push_back(std::move(r));
  }
  if (!pending.empty() && !out.empty()) {
    RawSegment& last = out.back();
    for (const auto& z : pending) {
      for (const auto& p : z.seg.waypoints) push_point(last.seg.waypoints, p);
      last.nodes.insert(last.nodes.end(), z.nodes.begin(), z.nodes.end());
    }
    last.seg.q_next = pending.back().seg.q_next;
    last.seg.goal_label = pending.back().seg.goal_label;  // same position: same label
  }
  return out;
}

void check_states(const std::vector<PathNode>& nodes, const automata::Buchi& nba, const char* part) {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].q < 0 || nodes[i].q >= nba.num_states())
      throw std::invalid_argument(std::string("decompose: ") + part + "[" + std::to_string(i) + "].q = " +
                                  std::to_string(nodes[i].q) + " is not a state of the automaton (" +
                                  std::to_string(nba.num_states()) + " states)");
}

}  // namespace

void decompose(Plan& plan, const automata::Buchi& nba) {
  plan.segments.clear();
  for (auto& s : plan.violation_steps) s.segment = -1;
  if (!plan.found || plan.prefix.empty()) return;
  check_states(plan.prefix, nba, "prefix");
  check_states(plan.suffix, nba, "suffix");

  const auto& pre = plan.prefix;
  const auto& suf = plan.suffix;
  const int n = static_cast<int>(pre.size());
  const int m = static_cast<int>(suf.size());
  // The state the automaton enters when it reads the junction's label: q(s_1), or the
  // junction's own state for a trivial suffix (a self-loop).
  const int junction_next = m >= 2 ? suf[1].q : pre.back().q;

  std::vector<RawSegment> prefix_segs = merge_zero_length(cut_runs(pre, 0, n - 1, -1, junction_next, "prefix"));
  std::vector<RawSegment> suffix_segs;
  if (m >= 2) suffix_segs = merge_zero_length(cut_runs(suf, 1, m - 1, 0, suf[1].q, "suffix"));

  // Node -> final segment index, per part.
  std::vector<int> seg_of_prefix(static_cast<std::size_t>(n), -1), seg_of_suffix(static_cast<std::size_t>(m), -1);
  int index = 0;
  for (auto* part : {&prefix_segs, &suffix_segs}) {
    const bool is_prefix = part == &prefix_segs;
    for (auto& r : *part) {
      r.seg.index = index;
      for (int k : r.nodes) (is_prefix ? seg_of_prefix : seg_of_suffix)[static_cast<std::size_t>(k)] = index;
      ++index;
    }
  }
  if (!suffix_segs.empty()) seg_of_suffix[0] = suffix_segs.back().seg.index;

  // Fallbacks for a part without segments (see the file comment).
  const int prefix_fallback = !suffix_segs.empty() ? suffix_segs.front().seg.index : -1;
  const int suffix_fallback = !prefix_segs.empty() ? prefix_segs.back().seg.index : -1;

  for (auto& r : prefix_segs) plan.segments.push_back(std::move(r.seg));
  for (auto& r : suffix_segs) plan.segments.push_back(std::move(r.seg));

  for (auto& s : plan.segments) {
    s.goal = goal_text(s.goal_label, plan.aps);
    s.violation = 0;
    s.cost_to_go.assign(s.waypoints.size(), 0.0);
    for (std::size_t k = s.waypoints.size(); k-- > 1;)
      s.cost_to_go[k - 1] = s.cost_to_go[k] + (s.waypoints[k] - s.waypoints[k - 1]).norm();
  }

  for (auto& step : plan.violation_steps) {
    const bool is_prefix = step.part == "prefix";
    const auto& owner = is_prefix ? seg_of_prefix : seg_of_suffix;
    const int node = step.q != step.q_next ? step.edge : step.edge + 1;
    int seg = node >= 0 && node < static_cast<int>(owner.size()) ? owner[static_cast<std::size_t>(node)] : -1;
    if (seg < 0) seg = is_prefix ? prefix_fallback : suffix_fallback;
    step.segment = seg;
    if (seg >= 0) plan.segments[static_cast<std::size_t>(seg)].violation += step.cost;
  }
}

bool is_hop(const HopFacts& segment, const HopFacts* before) {
  if (!before || segment.length > kHopLength || before->part != segment.part) return false;
  std::vector<std::string> a = segment.goal_label, b = before->goal_label;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
  b.erase(std::unique(b.begin(), b.end()), b.end());
  return a == b;
}

namespace {

HopFacts hop_facts(const Plan& plan, const Segment& s) {
  // The path length as the plan JSON gives it: the cost to go from the first waypoint.
  HopFacts f{s.part, s.cost_to_go.empty() ? 0.0 : s.cost_to_go.front(), {}};
  for (std::size_t i = 0; i < plan.aps.size() && i < 64; ++i)
    if (s.goal_label >> i & 1u) f.goal_label.push_back(plan.aps[i]);
  return f;
}

}  // namespace

bool is_hop(const Plan& plan, std::size_t index) {
  if (index == 0 || index >= plan.segments.size()) return false;
  const HopFacts before = hop_facts(plan, plan.segments[index - 1]);
  return is_hop(hop_facts(plan, plan.segments[index]), &before);
}

}  // namespace mvltl::planning
