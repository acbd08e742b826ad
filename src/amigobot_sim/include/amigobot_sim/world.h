// The static world: an MRPT occupancy grid (or nothing: an empty world is valid) plus the fast queries the
// simulator needs (exact ray casting and disc overlap) on a binary obstacle mask and its distance transform. A world
// built from shapes also keeps them as exact rectangles, in a bucket grid: there the sonar cone and the contact
// distance are computed on the rectangles (the grid only approximates them), and the grid is for the map and castRay.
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

/// A solid rectangle (a wall or a box of a shapes world): centre [m], half sizes along its own axes [m], and the
/// cosine and sine of its yaw (its x axis in the world frame).
struct Rectangle
{
  double centre_x, centre_y, half_x, half_y, cos_yaw, sin_yaw;
};

/// A cone (a sonar beam) in the plane: apex [m] and the unit vectors of its clockwise (right) and counter-clockwise
/// (left) edges; its half angle is below pi / 2, so it is the intersection of the two edges' inner half-planes.
struct Cone
{
  double x, y;
  double right_x, right_y, left_x, left_y;
};

/// The cone with apex (x, y) and half angle half_width [rad] (< pi / 2) around `heading` [rad].
Cone makeCone(double x, double y, double heading, double half_width);

/// Distance [m] from the point (x, y) to the rectangle (0 inside it).
double pointToRectangle(double x, double y, const Rectangle& rect);

/// Nearest distance [m] from `origin` to the part of the rectangle inside the infinite cone of half angle
/// half_width (< pi / 2) around `heading`, or +infinity when the rectangle does not meet the cone. 0 when the origin
/// is inside the rectangle.
double rectangleInCone(double origin_x, double origin_y, double heading, double half_width, const Rectangle& rect);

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
  /// Built from shapes: the exact rectangles decide the sonar cone and the contacts (not the grid).
  bool hasShapes() const { return !shapes_.empty(); }
  const std::vector<Rectangle>& shapes() const { return shapes_; }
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

  /// A lower bound [m] on the distance from (x, y) to any obstacle cell (from the distance transform; 0 outside the
  /// grid, +infinity in an empty world). Cheap: one table lookup. For the grid queries only: a shape's rectangle
  /// can reach a little beyond its cells.
  double clearanceLowerBound(double x, double y) const;

  /// Distance [m] from the point (x, y) to the nearest obstacle, or `reach` when no obstacle is closer than
  /// reach [m]; 0 inside one. A disc of radius r overlaps an obstacle iff this is < r. Exact against the rectangles
  /// of a shapes world, otherwise nearestGridObstacle.
  double nearestObstacle(double x, double y, double reach) const;

  /// As nearestObstacle, against the obstacle cells (exact against cell squares, 0 inside one).
  double nearestGridObstacle(double x, double y, double reach) const;

  /// Shapes world only: nearest distance [m] from (x, y) to the rectangles' points inside the cone of half angle
  /// half_width (< pi / 2) around `heading` and within max_range [m], or +infinity when there is none (also in a
  /// world without shapes). 0 when (x, y) is inside a rectangle. The cone's continuous minimum: no sampled rays.
  double nearestShapeInCone(double x, double y, double heading, double half_width, double max_range) const;
  double nearestShapeInCone(const Cone& cone, double max_range) const;

private:
  void buildMasks(float free_below);
  void indexShapes();
  /// Calls visit(index) once for every rectangle whose bucket range meets the box [lo_x, hi_x] x [lo_y, hi_y].
  template <typename Visit>
  void forShapesNear(double lo_x, double lo_y, double hi_x, double hi_y, Visit&& visit) const;
  double edtAt(int cx, int cy) const { return edt_[static_cast<size_t>(cy) * size_x_ + cx]; }

  std::shared_ptr<mrpt::maps::COccupancyGridMap2D> grid_;
  int size_x_{0};
  int size_y_{0};
  double min_x_{0.0};
  double min_y_{0.0};
  double resolution_{0.0};
  std::vector<unsigned char> obstacle_;
  std::vector<float> edt_;  ///< distance [m] from each cell centre to the nearest obstacle cell centre

  /// The shapes and their bucket index: a uniform grid of square buckets; bucket b lists (in bucket_items_, from
  /// bucket_start_[b] to bucket_start_[b + 1]) every rectangle whose bounding box meets it.
  std::vector<Rectangle> shapes_;
  struct BucketRange
  {
    int x0, y0, x1, y1;
  };
  std::vector<BucketRange> shape_buckets_;  ///< per rectangle: the buckets its bounding box covers
  double bucket_size_{0.0};
  double bucket_min_x_{0.0};
  double bucket_min_y_{0.0};
  int buckets_x_{0};
  int buckets_y_{0};
  std::vector<unsigned> bucket_start_;
  std::vector<unsigned> bucket_items_;
};

/// Loads a world file: a map_server YAML (has an `image` key: PGM P5/P2, `resolution`, `origin`, optional
/// `negate`, `occupied_thresh`, `free_thresh`, `mode: trinary`) or a shapes file (`resolution` default 0.01,
/// `margin` default 1.0, `walls: [[x0, y0, x1, y1, thickness], ...]`, `boxes: [[x, y, size_x, size_y, yaw], ...]`).
/// Throws std::runtime_error naming the file and key on any problem.
World loadWorldFile(const std::string& path);

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_WORLD_H
