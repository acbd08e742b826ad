// The static world: an MRPT occupancy grid (or nothing: an empty world is valid) plus the fast queries the
// simulator needs (exact ray casting and disc overlap) on a binary obstacle mask and its distance transform.
//
// Why not COccupancyGridMap2D::simulateScanRay: in MRPT 2.5.8 it stops at 80 % of the requested range and
// marches in 0.8-cell steps (so hits are only cell-accurate); ours walks the grid exactly (Amanatides-Woo) near
// obstacles and leaps through free space by the Euclidean distance transform (sphere tracing).
#ifndef AMIGOBOT_SIM_WORLD_H
#define AMIGOBOT_SIM_WORLD_H

#include <memory>
#include <string>
#include <vector>

#include <mrpt/maps/COccupancyGridMap2D.h>

namespace amigobot_sim
{
/// A wall segment from (x0, y0) to (x1, y1) [m] with a thickness [m] (the segment is its centre line).
struct Wall
{
  double x0, y0, x1, y1, thickness;
};

/// A solid box: centre (x, y) [m], full sizes along its own axes [m], yaw [rad].
struct Box
{
  double x, y, size_x, size_y, yaw;
};

class World
{
public:
  /// An empty world (no obstacles anywhere).
  World() = default;

  /// Takes ownership of a grid; cells whose p(free) is below free_below count as obstacles (MRPT convention:
  /// 1 = free, 0 = occupied; unknown 0.5 is treated as free so rays never go "invalid" on it).
  explicit World(std::unique_ptr<mrpt::maps::COccupancyGridMap2D> grid, float free_below = 0.35f);

  /// Rasterises walls and boxes into a grid of the given resolution [m] covering them plus a margin [m]. A cell is
  /// an obstacle when its centre lies inside a wall or box.
  static World fromShapes(const std::vector<Wall>& walls, const std::vector<Box>& boxes, double resolution,
                          double margin);

  bool empty() const { return !grid_; }
  const mrpt::maps::COccupancyGridMap2D* grid() const { return grid_.get(); }
  double resolution() const { return resolution_; }
  int sizeX() const { return size_x_; }
  int sizeY() const { return size_y_; }
  double minX() const { return min_x_; }
  double minY() const { return min_y_; }
  bool isObstacleCell(int cx, int cy) const { return obstacle_[static_cast<size_t>(cy) * size_x_ + cx] != 0; }
  size_t obstacleCellCount() const;

  /// Distance [m] along the ray from (x, y) with direction angle [rad] to the first obstacle cell, or +infinity
  /// when there is none within max_range [m]. A ray starting inside an obstacle returns 0. Outside the grid is
  /// free space.
  double castRay(double x, double y, double angle, double max_range) const;

  /// A lower bound [m] on the distance from (x, y) to any obstacle (from the distance transform; 0 outside the
  /// grid, +infinity in an empty world). Cheap: one table lookup.
  double clearanceLowerBound(double x, double y) const;

  /// Distance [m] from the point (x, y) to the nearest obstacle cell (exact against cell squares, 0 inside one),
  /// or `reach` when no obstacle is closer than reach [m]. A disc of radius r overlaps an obstacle iff this is < r.
  double nearestObstacle(double x, double y, double reach) const;

private:
  void buildMasks(float free_below);
  double edtAt(int cx, int cy) const { return edt_[static_cast<size_t>(cy) * size_x_ + cx]; }

  std::shared_ptr<mrpt::maps::COccupancyGridMap2D> grid_;
  int size_x_{0};
  int size_y_{0};
  double min_x_{0.0};
  double min_y_{0.0};
  double resolution_{0.0};
  std::vector<unsigned char> obstacle_;
  std::vector<float> edt_;  ///< distance [m] from each cell centre to the nearest obstacle cell centre
};

/// Loads a world file: a map_server YAML (has an `image` key: PGM P5/P2, `resolution`, `origin`, optional
/// `negate`, `occupied_thresh`, `free_thresh`, `mode: trinary`) or a shapes file (`resolution` default 0.01,
/// `margin` default 1.0, `walls: [[x0, y0, x1, y1, thickness], ...]`, `boxes: [[x, y, size_x, size_y, yaw], ...]`).
/// Throws std::runtime_error naming the file and key on any problem.
World loadWorldFile(const std::string& path);

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_WORLD_H
