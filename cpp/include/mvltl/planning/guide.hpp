#pragma once
/// \file guide.hpp
/// Where to sample when growing toward a region (TL-RRT*'s biased sampling: "a point
/// toward the region along a shortest path"). A coarse occupancy grid of the workspace and,
/// per region, a breadth-first distance field to it over free cells; `toward` walks the
/// field downhill from a point by about one steering step. Built lazily, per region.
/// Cost: one collision check per grid cell at construction (at most 10^4 cells in 2D, 27 000 in 3D).
#include <optional>
#include <random>
#include <vector>

#include "mvltl/geometry/collision_checker.hpp"
#include "mvltl/geometry/workspace.hpp"

namespace mvltl::planning {

class RegionGuide {
 public:
  /// `step`: the planner's steering step (sets the grid's resolution).
  RegionGuide(const geometry::Workspace& ws, const geometry::CollisionChecker& checker, double step);

  /// A point about `distance` along a shortest free route from `from` to the region named
  /// `region` (with a little Gaussian noise); nullopt when the region is unreachable from
  /// `from` on the grid or unknown.
  /// Grid steps from `p` to the region along free cells; -1 when unreachable or unknown.
  int distance(const geometry::Point& p, const std::string& region);

  std::optional<geometry::Point> toward(const geometry::Point& from, const std::string& region, double distance,
                                        std::mt19937_64& rng);

 private:
  int cell_of(const geometry::Point& p) const;
  geometry::Point centre_of(int cell) const;
  const std::vector<int>& field(const std::string& region);
  void neighbours(int cell, std::vector<int>& out) const;

  const geometry::Workspace& ws_;
  int n_[3] = {1, 1, 1};
  double size_[3] = {1, 1, 1};
  std::vector<char> free_;
  std::vector<std::pair<std::string, std::vector<int>>> fields_;
};

}  // namespace mvltl::planning
