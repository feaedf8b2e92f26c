#pragma once
/// \file free_space.hpp
/// An adaptive cell decomposition (quadtree in 2D, octree in 3D) of the robot centre's
/// configuration space: the workspace bounds, minus the obstacles inflated by the robot
/// radius, with each cell's labels. It is what the violation certificate
/// (certificate.hpp) reasons on.
///
/// Every leaf is classified *soundly*, from exact point-shape distances (geometry::distance):
///  - blocked: every point of the closed cell is in collision (all corners within the robot
///    radius of one convex obstacle: the distance to a convex set is convex, so its maximum
///    over a box is at a corner);
///  - free: no point of the cell is in collision (centre distance minus the half diagonal
///    exceeds the radius, for every obstacle);
///  - mixed: neither could be shown at the finest size.
/// Labels likewise: an AP is `in` on a cell (the whole closed cell lies in its convex
/// region), `out` (the cell misses the region) or `mixed`.
///
/// Refinement. A cell near obstacles (undecided, or within one cell side) or crossing a
/// region's boundary is split down to the coarse size of those constraints: a third of an
/// inflated obstacle's width (fine enough that a blocked band always holds a face-connected
/// chain of blocked cells), a quarter of a region's. Where two obstacles, or an obstacle and
/// a face of the bounds, lie on opposite sides of a cell (a passage), it is split until its
/// side is a third of the passage's width (then free cells run along the passage) or
/// `resolution`; where a region meets an undecided obstacle (a goal at a wall), down to
/// `resolution`. Obstacles side by side (a wall of boxes, a box on the floor) make no passage.
///
/// Cost. Each cell asks a bounding-volume hierarchy of the inflated obstacles (box_tree.hpp)
/// for the obstacles near it, so a cell costs O(log n + obstacles near it), not O(n): a large
/// cell that surely splits (one obstacle near it needs smaller cells) stops at the first such
/// obstacle, and the blocked test asks only the obstacles whose inflated box contains the cell.
/// A cell's status, labels and split are a function of the cell alone (and of the regions its
/// parent left undecided), which makes the decomposition refinable later: a decomposition
/// built without `resolve_passages` splits, on refine_passages(), exactly the leaves that one
/// built with it would have split, into the same cells.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "mvltl/geometry/box_tree.hpp"
#include "mvltl/geometry/workspace.hpp"

namespace mvltl::planning {

struct FreeSpaceOptions {
  /// Side of the smallest cells (workspace units); <= 0: the longest side of the bounds / 1024
  /// in 2D, / 512 in 3D (a 10 m world: about 1 and 2 cm, fine enough for free cells along a
  /// passage 5 cm wider than the robot).
  double resolution = 0.0;
  /// Cells with one undecided constraint stop at this side; <= 0: a third of the thinnest
  /// inflated obstacle (never below `resolution`).
  double coarse = 0.0;
  /// Split the cells of passages until free cells run along them (the witness roadmap needs
  /// them; the lower bound does not: a cell not proven blocked is passable to it anyway).
  /// Either way, cells where two inflated obstacles overlap are split to `resolution`, so
  /// that a gap just narrower than the robot stays sealed.
  bool resolve_passages = true;
  /// At most this many tree nodes (about 100 bytes each with their cells): a decomposition
  /// that needs more throws std::invalid_argument naming the resolution, instead of running
  /// out of memory (3D, resolution 1e-4 m: bad_alloc at 4 GB). The examples need < 100 000.
  std::size_t max_nodes = 8'000'000;
  /// Polled as the decomposition grows (every 1024 nodes, every 1024 cells' adjacency): true
  /// stops it with DecompositionStopped (the planner passes its time limit and Ctrl-C).
  std::function<bool()> stop;
};

/// The decomposition was stopped by FreeSpaceOptions::stop (the planner's time limit).
class DecompositionStopped : public std::runtime_error {
 public:
  DecompositionStopped() : std::runtime_error("free space: the decomposition was stopped") {}
};

enum class CellStatus : std::uint8_t { free, blocked, mixed };

/// A leaf cell. Integer corners on the lattice of the finest cells (see FreeSpace::point).
struct Cell {
  std::int64_t lo[3] = {0, 0, 0};
  std::int64_t hi[3] = {0, 0, 0};
  CellStatus status = CellStatus::mixed;
  std::uint64_t label_in = 0;     ///< APs that hold on the whole cell
  std::uint64_t label_mixed = 0;  ///< APs that hold on part of it
};

class FreeSpace {
 public:
  /// `aps`: the AP order of the label masks (the automaton's). APs the workspace defines no
  /// region for (the obstacle label among them: it never holds where the robot is free) are
  /// never set.
  FreeSpace(const geometry::Workspace& ws, const std::vector<std::string>& aps, const FreeSpaceOptions& options = {});

  /// Splits the cells of passages as a decomposition built with `resolve_passages` would, in
  /// place: afterwards cells(), touching() and every query are those of FreeSpace(ws, aps,
  /// options with resolve_passages = true), cell for cell and in the same order. Revisits only
  /// the leaves marked while building (those such a decomposition splits further), so the
  /// lower bound's decomposition serves the witness for the cost of the passages alone. Polls
  /// `stop` as the constructor does; true throws DecompositionStopped and leaves this
  /// decomposition unusable. Does nothing when passages are resolved already.
  void refine_passages(const std::function<bool()>& stop = {});
  bool resolves_passages() const { return options_.resolve_passages; }

  int dimension() const { return dim_; }
  const std::vector<Cell>& cells() const { return cells_; }
  /// Pairs (i < j) of leaves that are not blocked and whose closed boxes intersect (faces,
  /// edges or corners).
  const std::vector<std::pair<int, int>>& touching() const { return touching_; }
  /// True when the two leaves share a (d-1)-dimensional piece of face.
  bool face_adjacent(int a, int b) const;
  /// A leaf whose closed box contains p (p inside the bounds), else -1.
  int locate(const geometry::Point& p) const;

  geometry::Point point(const std::int64_t (&lattice)[3]) const;
  geometry::Point centre(int cell) const;
  /// Centre of the shared face piece of two face-adjacent leaves.
  geometry::Point face_centre(int a, int b) const;
  double resolution() const { return unit_max_; }
  double coarse() const { return coarse_; }

 private:
  struct TreeNode {
    std::int64_t lo[3], hi[3];
    int first_child = -1;  // children are contiguous; -1: a leaf
    int num_children = 0;
    int leaf = -1;         // index into cells_ (leaves only)
    bool splits_for_passages = false;  // a leaf that resolve_passages would split further
  };
  // The constraints of the world, with the cell side at which a cell near one of them alone
  // stops splitting (copies: the decomposition may be refined after the workspace is gone).
  struct Obstacle { geometry::Shape shape; double coarse; };
  struct Region { int bit; geometry::Shape shape; double coarse; };
  struct Refiner;
  void set_up(const geometry::Workspace& ws, const std::vector<std::string>& aps);
  void find_touching();
  void renumber_leaves();

  int dim_ = 2;
  geometry::Point origin_ = geometry::Point::Zero();
  double unit_[3] = {1, 1, 1};  // side of a lattice step per axis
  double unit_max_ = 1.0;
  double coarse_ = 0.0;
  double resolution_ = 0.0;     // the stop size of every cell
  double radius_ = 0.0;         // the robot's
  double eps_ = 0.0;            // slack of the distance tests (1e-9 of the longest side)
  std::int64_t limit_[3] = {0, 0, 0};  // the lattice's extent
  int depth_ = 0;               // lattice steps per root cell = 2^depth_
  FreeSpaceOptions options_;
  std::vector<Obstacle> obstacles_;
  std::vector<geometry::Aabb> grown_;  // their boxes grown by the radius (+ eps)
  geometry::BoxTree obstacle_index_;  // of grown_
  std::vector<Region> regions_;
  std::vector<TreeNode> nodes_;
  std::vector<int> roots_;
  std::vector<Cell> cells_;
  std::vector<std::pair<int, int>> touching_;
};

}  // namespace mvltl::planning
