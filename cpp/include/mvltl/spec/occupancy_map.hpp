// Occupancy grid maps as obstacles: the ROS map_server format (a YAML file naming an image, its
// resolution and origin, and the thresholds that classify a pixel), read into a grid of
// occupied / free / unknown cells and turned into few boxes (maximal runs merged across rows).
//
// Pixel p in [0, 255] (colour: the mean of the channels) has occupancy (255 - p) / 255, or
// p / 255 with `negate: 1`; above occupied_thresh it is occupied, below free_thresh free, else
// unknown (map_server's trinary mode). The image's first row is the map's top (largest y);
// `origin` is the lower-left corner of the lower-left pixel, [x, y, yaw] with yaw 0.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "mvltl/geometry/shape.hpp"

namespace mvltl::spec {

enum class MapCell : std::int8_t { free = 0, occupied = 1, unknown = -1 };

struct OccupancyGrid {
  int width = 0, height = 0;         ///< cells
  double resolution = 0.0;           ///< metres per cell
  double origin_x = 0.0, origin_y = 0.0;
  std::vector<MapCell> cells;        ///< row-major from the lowest row (y = origin_y) up
  MapCell at(int column, int row) const { return cells[static_cast<std::size_t>(row) * width + column]; }
};

/// Reads a map_server YAML file and its image (PGM P2/P5, or PNG through libpng). Throws
/// SpecError naming the file and key (a missing or unreadable image, a bad threshold, a yaw).
OccupancyGrid load_occupancy_map(const std::string& yaml_path);

/// The occupied cells (and the unknown ones when `unknown_is_obstacle`) as 2D boxes: runs of a
/// row, merged with the identical run of the rows above; they cover those cells exactly.
std::vector<geometry::Shape> occupied_boxes(const OccupancyGrid& grid, bool unknown_is_obstacle);

/// A 3D voxel map: a YAML file with `voxels` (a NumPy .npy array of shape (nx, ny, nz), C order,
/// bool / integer / float: nonzero is occupied), `resolution` (m per voxel) and `origin`
/// ([x, y, z] of voxel (0, 0, 0)'s lower corner). Voxel (i, j, k) spans origin + [i, j, k] *
/// resolution to origin + [i + 1, j + 1, k + 1] * resolution.
struct VoxelGrid {
  int nx = 0, ny = 0, nz = 0;
  double resolution = 0.0;
  geometry::Point origin = geometry::Point::Zero();
  std::vector<std::uint8_t> occupied;  ///< index (i * ny + j) * nz + k
  bool at(int i, int j, int k) const { return occupied[(static_cast<std::size_t>(i) * ny + j) * nz + k] != 0; }
};

/// Reads a voxel map's YAML and its .npy array. Throws SpecError naming the file and key.
VoxelGrid load_voxel_map(const std::string& yaml_path);

/// The occupied voxels as 3D boxes: runs along x, merged across y in each layer, then identical
/// rectangles across z; they cover exactly the occupied voxels.
std::vector<geometry::Shape> occupied_boxes(const VoxelGrid& grid);

}  // namespace mvltl::spec
