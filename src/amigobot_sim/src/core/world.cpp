#include "amigobot_sim/world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace amigobot_sim
{
namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();

// Felzenszwalb-Huttenlocher 1D squared distance transform of f (unit spacing) into d; v and z are work space of
// sizes n and n + 1.
void distanceTransform1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                         std::vector<double>& z)
{
  const int n = static_cast<int>(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -INF;
  z[1] = INF;
  auto intersection = [&f](int q, int p) {
    return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q)
  {
    double s = intersection(q, v[k]);
    while (s <= z[k])
    {
      --k;
      s = intersection(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = INF;
  }
  k = 0;
  for (int q = 0; q < n; ++q)
  {
    while (z[k + 1] < q)
    {
      ++k;
    }
    const double diff = q - v[k];
    d[q] = diff * diff + f[v[k]];
  }
}

// Distance from point (px, py) to the axis-aligned square [x0, x0 + side] x [y0, y0 + side].
double pointToSquare(double px, double py, double x0, double y0, double side)
{
  const double dx = std::max({x0 - px, 0.0, px - (x0 + side)});
  const double dy = std::max({y0 - py, 0.0, py - (y0 + side)});
  return std::hypot(dx, dy);
}

// Bucket side of the shapes index [m]: a fifth of the default sonar range, so that a cone's bounding box covers a
// few dozen buckets and a rectangle's bounding box only the buckets it passes through.
constexpr double SHAPE_BUCKET_SIZE = 1.0;

double cross(double ax, double ay, double bx, double by)
{
  return ax * by - ay * bx;
}

// Corners of a rectangle, counter-clockwise.
std::array<std::array<double, 2>, 4> corners(const Rectangle& r)
{
  const double ux = r.half_x * r.cos_yaw;  // half the x side, in the world frame
  const double uy = r.half_x * r.sin_yaw;
  const double vx = -r.half_y * r.sin_yaw;  // half the y side
  const double vy = r.half_y * r.cos_yaw;
  return {{{r.centre_x - ux - vx, r.centre_y - uy - vy},
           {r.centre_x + ux - vx, r.centre_y + uy - vy},
           {r.centre_x + ux + vx, r.centre_y + uy + vy},
           {r.centre_x - ux + vx, r.centre_y - uy + vy}}};
}

// Axis-aligned bounding box of a rectangle: lo_x, lo_y, hi_x, hi_y.
std::array<double, 4> boundingBox(const Rectangle& r)
{
  const double ex = std::abs(r.half_x * r.cos_yaw) + std::abs(r.half_y * r.sin_yaw);
  const double ey = std::abs(r.half_x * r.sin_yaw) + std::abs(r.half_y * r.cos_yaw);
  return {r.centre_x - ex, r.centre_y - ey, r.centre_x + ex, r.centre_y + ey};
}

/// [min x, min y, max x, max y] of every rectangle's bounding box (+-inf for none).
std::array<double, 4> boundingBoxOf(const std::vector<Rectangle>& rects)
{
  std::array<double, 4> all{INF, INF, -INF, -INF};
  for (const auto& r : rects)
  {
    const auto box = boundingBox(r);
    all[0] = std::min(all[0], box[0]);
    all[1] = std::min(all[1], box[1]);
    all[2] = std::max(all[2], box[2]);
    all[3] = std::max(all[3], box[3]);
  }
  return all;
}

std::string dirName(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

// Reads a binary (P5, 8 or 16 bit) or ASCII (P2) PGM. Values are scaled to [0, 1] (1 = white).
void readPgm(const std::string& path, int& width, int& height, std::vector<float>& values)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw std::runtime_error("cannot open map image '" + path + "'");
  }
  auto next_token = [&in, &path]() {
    std::string token;
    while (in >> std::ws && in.peek() == '#')
    {
      std::string comment;
      std::getline(in, comment);
    }
    if (!(in >> token))
    {
      throw std::runtime_error("truncated PGM header in '" + path + "'");
    }
    return token;
  };
  const std::string magic = next_token();
  if (magic != "P5" && magic != "P2")
  {
    throw std::runtime_error("map image '" + path + "' is not a PGM (P5/P2); got magic '" + magic + "'");
  }
  try
  {
    width = std::stoi(next_token());
    height = std::stoi(next_token());
    const int max_value = std::stoi(next_token());
    if (width <= 0 || height <= 0 || max_value <= 0 || max_value > 65535)
    {
      throw std::runtime_error("bad size or maximum value");
    }
    values.assign(static_cast<size_t>(width) * height, 0.0f);
    if (magic == "P5")
    {
      in.get();  // the single whitespace after the header
      const int bytes = max_value > 255 ? 2 : 1;
      std::vector<unsigned char> raw(values.size() * bytes);
      if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size())))
      {
        throw std::runtime_error("truncated pixel data");
      }
      for (size_t i = 0; i < values.size(); ++i)
      {
        const int pixel = bytes == 2 ? (raw[2 * i] << 8) | raw[2 * i + 1] : raw[i];
        values[i] = static_cast<float>(pixel) / static_cast<float>(max_value);
      }
    }
    else
    {
      for (float& value : values)
      {
        value = static_cast<float>(std::stoi(next_token())) / static_cast<float>(max_value);
      }
    }
  }
  catch (const std::logic_error& e)  // std::stoi
  {
    throw std::runtime_error("malformed PGM '" + path + "': " + e.what());
  }
  catch (const std::runtime_error& e)
  {
    throw std::runtime_error("malformed PGM '" + path + "': " + e.what());
  }
}

World loadMapServerYaml(const YAML::Node& root, const std::string& path)
{
  auto required = [&root, &path](const char* key) {
    if (!root[key])
    {
      throw std::runtime_error("map file '" + path + "': missing key '" + key + "'");
    }
    return root[key];
  };
  std::string image = required("image").as<std::string>();
  if (image.empty() || image[0] != '/')
  {
    image = dirName(path) + "/" + image;
  }
  const double resolution = required("resolution").as<double>();
  const auto origin = required("origin").as<std::vector<double>>();
  if (!(resolution > 0.0) || !std::isfinite(resolution))
  {
    throw std::runtime_error("map file '" + path + "': 'resolution' must be a positive number of metres");
  }
  if (origin.size() != 3 || !std::isfinite(origin[0]) || !std::isfinite(origin[1]))
  {
    throw std::runtime_error("map file '" + path + "': 'origin' must be [x, y, yaw]");
  }
  if (std::abs(origin[2]) > 1e-9)
  {
    throw std::runtime_error("map file '" + path + "': a rotated origin (yaw != 0) is not supported");
  }
  const bool negate = root["negate"] ? root["negate"].as<int>() != 0 : false;
  const double occupied_thresh = root["occupied_thresh"] ? root["occupied_thresh"].as<double>() : 0.65;
  const double free_thresh = root["free_thresh"] ? root["free_thresh"].as<double>() : 0.196;

  int width = 0;
  int height = 0;
  std::vector<float> pixels;
  readPgm(image, width, height, pixels);

  auto grid = std::make_unique<mrpt::maps::COccupancyGridMap2D>(
      static_cast<float>(origin[0]), static_cast<float>(origin[0] + width * resolution), static_cast<float>(origin[1]),
      static_cast<float>(origin[1] + height * resolution), static_cast<float>(resolution));
  const int size_x = static_cast<int>(grid->getSizeX());
  const int size_y = static_cast<int>(grid->getSizeY());
  for (int row = 0; row < height; ++row)
  {
    for (int col = 0; col < width; ++col)
    {
      const float white = pixels[static_cast<size_t>(row) * width + col];
      const double occupancy = negate ? white : 1.0 - white;  // map_server's convention
      float p_free = 0.5f;                                    // unknown
      if (occupancy > occupied_thresh)
      {
        p_free = 0.0f;
      }
      else if (occupancy < free_thresh)
      {
        p_free = 1.0f;
      }
      const int cy = height - 1 - row;  // image row 0 is the top (largest y)
      if (col < size_x && cy < size_y)
      {
        grid->setCell(col, cy, p_free);
      }
    }
  }
  return World(std::move(grid));
}

std::vector<double> numberList(const YAML::Node& node, size_t expected, const std::string& where)
{
  if (!node.IsSequence() || node.size() != expected)
  {
    throw std::runtime_error(where + " must be a list of " + std::to_string(expected) + " numbers");
  }
  std::vector<double> values;
  for (const auto& item : node)
  {
    values.push_back(item.as<double>());
    if (!std::isfinite(values.back()))
    {
      throw std::runtime_error(where + " contains a non-finite number");
    }
  }
  return values;
}

}  // namespace

double pointToRectangle(double x, double y, const Rectangle& rect)
{
  const double dx = x - rect.centre_x;
  const double dy = y - rect.centre_y;
  const double along = std::abs(rect.cos_yaw * dx + rect.sin_yaw * dy);  // in the rectangle's own frame
  const double across = std::abs(-rect.sin_yaw * dx + rect.cos_yaw * dy);
  const double out_x = std::max(along - rect.half_x, 0.0);
  const double out_y = std::max(across - rect.half_y, 0.0);
  return std::sqrt(out_x * out_x + out_y * out_y);  // not std::hypot: slower, and no overflow to guard against
}

Cone makeCone(double x, double y, double heading, double half_width)
{
  return {x,
          y,
          std::cos(heading - half_width),
          std::sin(heading - half_width),
          std::cos(heading + half_width),
          std::sin(heading + half_width)};
}

namespace
{
double rectangleInCone(const Cone& cone, const Rectangle& rect)
{
  const double origin_x = cone.x;
  const double origin_y = cone.y;
  if (pointToRectangle(origin_x, origin_y, rect) == 0.0)
  {
    return 0.0;
  }
  // The origin is outside, so the nearest point of rectangle-and-cone lies on the rectangle's boundary (from a point
  // inside the rectangle on a cone edge one can still move toward the origin): clip each side to the cone, which
  // for half_width < pi / 2 is the intersection of two half-planes, and take the nearest point of what remains.
  const auto corner = corners(rect);
  std::array<double, 4> px{}, py{}, left_of_right{}, right_of_left{};
  for (int k = 0; k < 4; ++k)
  {
    px[k] = corner[k][0] - origin_x;
    py[k] = corner[k][1] - origin_y;
    left_of_right[k] = cross(cone.right_x, cone.right_y, px[k], py[k]);  // >= 0: not beyond the clockwise edge
    right_of_left[k] = cross(px[k], py[k], cone.left_x, cone.left_y);    // >= 0: not beyond the other edge
  }
  double nearest = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k)
  {
    const int next = (k + 1) % 4;
    double lo = 0.0;  // the side is corner k + s (corner next - corner k), s in [lo, hi]
    double hi = 1.0;
    auto clip = [&lo, &hi](double at_start, double at_end) {
      if (at_start < 0.0 && at_end < 0.0)
      {
        hi = -1.0;
      }
      else if (at_start < 0.0)
      {
        lo = std::max(lo, at_start / (at_start - at_end));
      }
      else if (at_end < 0.0)
      {
        hi = std::min(hi, at_start / (at_start - at_end));
      }
    };
    clip(left_of_right[k], left_of_right[next]);
    clip(right_of_left[k], right_of_left[next]);
    if (lo > hi)
    {
      continue;
    }
    const double side_x = px[next] - px[k];
    const double side_y = py[next] - py[k];
    const double length_sq = side_x * side_x + side_y * side_y;
    const double foot = length_sq > 0.0 ? -(px[k] * side_x + py[k] * side_y) / length_sq : 0.0;
    const double s = std::clamp(foot, lo, hi);
    const double near_x = px[k] + s * side_x;
    const double near_y = py[k] + s * side_y;
    nearest = std::min(nearest, std::sqrt(near_x * near_x + near_y * near_y));
  }
  return nearest;
}
}  // namespace

double rectangleInCone(double origin_x, double origin_y, double heading, double half_width, const Rectangle& rect)
{
  return rectangleInCone(makeCone(origin_x, origin_y, heading, half_width), rect);
}

World::World(std::unique_ptr<mrpt::maps::COccupancyGridMap2D> grid, float free_below) : grid_(std::move(grid))
{
  if (grid_)
  {
    buildMasks(free_below);
  }
}

void World::buildMasks(float free_below)
{
  size_x_ = static_cast<int>(grid_->getSizeX());
  size_y_ = static_cast<int>(grid_->getSizeY());
  min_x_ = grid_->getXMin();
  min_y_ = grid_->getYMin();
  resolution_ = grid_->getResolution();
  const size_t cells = static_cast<size_t>(size_x_) * size_y_;
  obstacle_.assign(cells, 0);
  for (int cy = 0; cy < size_y_; ++cy)
  {
    for (int cx = 0; cx < size_x_; ++cx)
    {
      obstacle_[static_cast<size_t>(cy) * size_x_ + cx] = grid_->getCell(cx, cy) < free_below ? 1 : 0;
    }
  }
  // Exact Euclidean distance transform (squared, in cells): columns, then rows. "far" must stay finite so that the
  // parabola intersections do not produce inf - inf.
  const double far = 1e12;
  std::vector<double> squared(cells);
  for (size_t i = 0; i < cells; ++i)
  {
    squared[i] = obstacle_[i] ? 0.0 : far;
  }
  const int longest = std::max(size_x_, size_y_);
  std::vector<double> f, d, z(longest + 1);
  std::vector<int> v(longest);
  f.resize(size_y_);
  d.resize(size_y_);
  for (int cx = 0; cx < size_x_; ++cx)
  {
    for (int cy = 0; cy < size_y_; ++cy)
    {
      f[cy] = squared[static_cast<size_t>(cy) * size_x_ + cx];
    }
    distanceTransform1d(f, d, v, z);
    for (int cy = 0; cy < size_y_; ++cy)
    {
      squared[static_cast<size_t>(cy) * size_x_ + cx] = d[cy];
    }
  }
  f.resize(size_x_);
  d.resize(size_x_);
  for (int cy = 0; cy < size_y_; ++cy)
  {
    std::copy_n(squared.begin() + static_cast<long>(cy) * size_x_, size_x_, f.begin());
    distanceTransform1d(f, d, v, z);
    std::copy_n(d.begin(), size_x_, squared.begin() + static_cast<long>(cy) * size_x_);
  }
  edt_.resize(cells);
  for (size_t i = 0; i < cells; ++i)
  {
    edt_[i] = squared[i] >= 0.5 * far ? std::numeric_limits<float>::infinity() :
                                        static_cast<float>(std::sqrt(squared[i]) * resolution_);
  }
}

size_t World::obstacleCellCount() const
{
  return static_cast<size_t>(std::count(obstacle_.begin(), obstacle_.end(), 1));
}

World World::fromShapes(const std::vector<Wall>& walls, const std::vector<Box>& boxes, double resolution, double margin)
{
  if (walls.empty() && boxes.empty())
  {
    return World();
  }
  if (!(resolution > 0.0) || !(margin >= 0.0))
  {
    throw std::runtime_error("world: resolution must be > 0 and margin >= 0");
  }
  std::vector<Rectangle> rects;
  for (const auto& w : walls)
  {
    const double length = std::hypot(w.x1 - w.x0, w.y1 - w.y0);
    const double yaw = std::atan2(w.y1 - w.y0, w.x1 - w.x0);
    rects.push_back(
        {0.5 * (w.x0 + w.x1), 0.5 * (w.y0 + w.y1), 0.5 * length, 0.5 * w.thickness, std::cos(yaw), std::sin(yaw)});
  }
  for (const auto& b : boxes)
  {
    rects.push_back({b.x, b.y, 0.5 * b.size_x, 0.5 * b.size_y, std::cos(b.yaw), std::sin(b.yaw)});
  }
  auto [lo_x, lo_y, hi_x, hi_y] = boundingBoxOf(rects);
  // Grid bounds on multiples of the resolution, so that axis-aligned walls on round coordinates have their faces
  // exactly on cell boundaries.
  lo_x = std::floor((lo_x - margin) / resolution) * resolution;
  lo_y = std::floor((lo_y - margin) / resolution) * resolution;
  hi_x = std::ceil((hi_x + margin) / resolution) * resolution;
  hi_y = std::ceil((hi_y + margin) / resolution) * resolution;
  auto grid = std::make_unique<mrpt::maps::COccupancyGridMap2D>(static_cast<float>(lo_x), static_cast<float>(hi_x),
                                                                static_cast<float>(lo_y), static_cast<float>(hi_y),
                                                                static_cast<float>(resolution));
  grid->fill(1.0f);
  const double gx0 = grid->getXMin();
  const double gy0 = grid->getYMin();
  const double res = grid->getResolution();
  const int nx = static_cast<int>(grid->getSizeX());
  const int ny = static_cast<int>(grid->getSizeY());
  for (const auto& r : rects)
  {
    const double c = r.cos_yaw;
    const double s = r.sin_yaw;
    const auto box = boundingBox(r);
    const int x_begin = std::max(0, static_cast<int>(std::floor((box[0] - gx0) / res)));
    const int x_end = std::min(nx - 1, static_cast<int>(std::ceil((box[2] - gx0) / res)));
    const int y_begin = std::max(0, static_cast<int>(std::floor((box[1] - gy0) / res)));
    const int y_end = std::min(ny - 1, static_cast<int>(std::ceil((box[3] - gy0) / res)));
    const double tolerance = 1e-9;  // centres exactly on a face count as inside
    for (int iy = y_begin; iy <= y_end; ++iy)
    {
      for (int ix = x_begin; ix <= x_end; ++ix)
      {
        const double px = gx0 + (ix + 0.5) * res - r.centre_x;
        const double py = gy0 + (iy + 0.5) * res - r.centre_y;
        const double u = c * px + s * py;
        const double v = -s * px + c * py;
        if (std::abs(u) <= r.half_x + tolerance && std::abs(v) <= r.half_y + tolerance)
        {
          grid->setCell(ix, iy, 0.0f);
        }
      }
    }
  }
  World world(std::move(grid));
  world.shapes_ = std::move(rects);
  world.indexShapes();
  return world;
}

void World::indexShapes()
{
  const auto [lo_x, lo_y, hi_x, hi_y] = boundingBoxOf(shapes_);
  bucket_size_ = SHAPE_BUCKET_SIZE;
  bucket_min_x_ = lo_x;
  bucket_min_y_ = lo_y;
  buckets_x_ = std::max(1, static_cast<int>(std::ceil((hi_x - lo_x) / bucket_size_)));
  buckets_y_ = std::max(1, static_cast<int>(std::ceil((hi_y - lo_y) / bucket_size_)));
  auto bucket = [](double value, double origin, double size, int count) {
    return std::clamp(static_cast<int>(std::floor((value - origin) / size)), 0, count - 1);
  };
  shape_buckets_.clear();
  std::vector<unsigned> counts(static_cast<size_t>(buckets_x_) * buckets_y_ + 1, 0);
  for (const auto& r : shapes_)
  {
    const auto box = boundingBox(r);
    const BucketRange range{bucket(box[0], bucket_min_x_, bucket_size_, buckets_x_),
                            bucket(box[1], bucket_min_y_, bucket_size_, buckets_y_),
                            bucket(box[2], bucket_min_x_, bucket_size_, buckets_x_),
                            bucket(box[3], bucket_min_y_, bucket_size_, buckets_y_)};
    shape_buckets_.push_back(range);
    for (int by = range.y0; by <= range.y1; ++by)
    {
      for (int bx = range.x0; bx <= range.x1; ++bx)
      {
        ++counts[static_cast<size_t>(by) * buckets_x_ + bx + 1];
      }
    }
  }
  // Compressed rows: bucket_start_ is the running sum of the counts; then each bucket is filled in order.
  bucket_start_.assign(counts.size(), 0);
  for (size_t b = 1; b < counts.size(); ++b)
  {
    bucket_start_[b] = bucket_start_[b - 1] + counts[b];
  }
  bucket_items_.assign(bucket_start_.back(), 0);
  std::vector<unsigned> filled(bucket_start_.begin(), bucket_start_.end() - 1);
  for (unsigned i = 0; i < shapes_.size(); ++i)
  {
    const BucketRange& range = shape_buckets_[i];
    for (int by = range.y0; by <= range.y1; ++by)
    {
      for (int bx = range.x0; bx <= range.x1; ++bx)
      {
        bucket_items_[filled[static_cast<size_t>(by) * buckets_x_ + bx]++] = i;
      }
    }
  }
}

template <typename Visit>
void World::forShapesNear(double lo_x, double lo_y, double hi_x, double hi_y, Visit&& visit) const
{
  if (shapes_.empty())
  {
    return;
  }
  const double x0 = std::floor((lo_x - bucket_min_x_) / bucket_size_);
  const double x1 = std::floor((hi_x - bucket_min_x_) / bucket_size_);
  const double y0 = std::floor((lo_y - bucket_min_y_) / bucket_size_);
  const double y1 = std::floor((hi_y - bucket_min_y_) / bucket_size_);
  if (x1 < 0.0 || y1 < 0.0 || x0 >= buckets_x_ || y0 >= buckets_y_)
  {
    return;  // the box misses every shape's bounding box
  }
  const int bx0 = std::max(0, static_cast<int>(x0));
  const int by0 = std::max(0, static_cast<int>(y0));
  const int bx1 = std::min(buckets_x_ - 1, static_cast<int>(x1));
  const int by1 = std::min(buckets_y_ - 1, static_cast<int>(y1));
  for (int by = by0; by <= by1; ++by)
  {
    for (int bx = bx0; bx <= bx1; ++bx)
    {
      const size_t b = static_cast<size_t>(by) * buckets_x_ + bx;
      for (unsigned k = bucket_start_[b]; k < bucket_start_[b + 1]; ++k)
      {
        const unsigned i = bucket_items_[k];
        // A rectangle is listed in every bucket it covers: visit it only in the first of them inside the box.
        const BucketRange& range = shape_buckets_[i];
        if (bx == std::max(bx0, range.x0) && by == std::max(by0, range.y0))
        {
          visit(i);
        }
      }
    }
  }
}

double World::nearestShapeInCone(double x, double y, double heading, double half_width, double max_range) const
{
  return nearestShapeInCone(makeCone(x, y, heading, half_width), max_range);
}

double World::nearestShapeInCone(const Cone& cone, double max_range) const
{
  if (shapes_.empty() || !(max_range >= 0.0))
  {
    return INF;
  }
  const double x = cone.x;
  const double y = cone.y;
  // Bounding box of the sector: the apex, the two edge ends, and the arc's extreme points along the axes.
  double lo_x = std::min({x, x + max_range * cone.right_x, x + max_range * cone.left_x});
  double hi_x = std::max({x, x + max_range * cone.right_x, x + max_range * cone.left_x});
  double lo_y = std::min({y, y + max_range * cone.right_y, y + max_range * cone.left_y});
  double hi_y = std::max({y, y + max_range * cone.right_y, y + max_range * cone.left_y});
  // An axis direction u is inside the cone when it is not beyond either edge: cross(right, u) >= 0 <= cross(u, left).
  if (-cone.right_y >= 0.0 && cone.left_y >= 0.0)
  {
    hi_x = x + max_range;  // +x
  }
  if (cone.right_y >= 0.0 && -cone.left_y >= 0.0)
  {
    lo_x = x - max_range;  // -x
  }
  if (cone.right_x >= 0.0 && -cone.left_x >= 0.0)
  {
    hi_y = y + max_range;  // +y
  }
  if (-cone.right_x >= 0.0 && cone.left_x >= 0.0)
  {
    lo_y = y - max_range;  // -y
  }
  double nearest = INF;
  forShapesNear(lo_x, lo_y, hi_x, hi_y, [&](unsigned i) {
    const Rectangle& rect = shapes_[i];
    if (pointToRectangle(x, y, rect) < std::min(nearest, max_range + 1e-12))  // else it cannot be nearer
    {
      nearest = std::min(nearest, rectangleInCone(cone, rect));
    }
  });
  if (nearest > max_range)
  {
    return INF;
  }
  return nearest;
}

double World::castRay(double x, double y, double angle, double max_range) const
{
  if (!grid_ || !(max_range > 0.0))
  {
    return INF;
  }
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  const double max_x = min_x_ + size_x_ * resolution_;
  const double max_y = min_y_ + size_y_ * resolution_;
  // Clip the ray to the grid rectangle (slab method); outside the grid is free space.
  double t0 = 0.0;
  double t1 = max_range;
  auto clip = [&t0, &t1](double origin, double direction, double lo, double hi) {
    if (std::abs(direction) < 1e-15)
    {
      return origin >= lo && origin <= hi;
    }
    double ta = (lo - origin) / direction;
    double tb = (hi - origin) / direction;
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    return t0 <= t1;
  };
  if (!clip(x, dx, min_x_, max_x) || !clip(y, dy, min_y_, max_y))
  {
    return INF;
  }
  const double leap_margin = std::sqrt(2.0) * resolution_;
  const int step_x = dx > 0 ? 1 : -1;
  const int step_y = dy > 0 ? 1 : -1;
  const double delta_x = std::abs(dx) < 1e-15 ? INF : resolution_ / std::abs(dx);
  const double delta_y = std::abs(dy) < 1e-15 ? INF : resolution_ / std::abs(dy);
  double t = t0;
  while (t <= t1)
  {
    const double px = x + t * dx;
    const double py = y + t * dy;
    int cx = std::clamp(static_cast<int>(std::floor((px - min_x_) / resolution_)), 0, size_x_ - 1);
    int cy = std::clamp(static_cast<int>(std::floor((py - min_y_) / resolution_)), 0, size_y_ - 1);
    const double clearance = edtAt(cx, cy);
    if (clearance == 0.0)
    {
      return t;
    }
    const double leap = clearance - leap_margin;
    if (leap > 2.0 * resolution_)
    {
      t += leap;  // no obstacle cell can be closer than this to any point of the current cell
      continue;
    }
    // Exact cell walk (Amanatides-Woo) over a few cells, then try leaping again.
    double t_max_x = delta_x == INF ? INF : (min_x_ + (cx + (step_x > 0 ? 1 : 0)) * resolution_ - x) / dx;
    double t_max_y = delta_y == INF ? INF : (min_y_ + (cy + (step_y > 0 ? 1 : 0)) * resolution_ - y) / dy;
    double t_enter = t;
    for (int walked = 0; walked < 8; ++walked)
    {
      if (t_max_x < t_max_y)
      {
        t_enter = t_max_x;
        cx += step_x;
        t_max_x += delta_x;
      }
      else
      {
        t_enter = t_max_y;
        cy += step_y;
        t_max_y += delta_y;
      }
      if (t_enter > t1 || cx < 0 || cy < 0 || cx >= size_x_ || cy >= size_y_)
      {
        return INF;
      }
      if (isObstacleCell(cx, cy))
      {
        return std::max(t_enter, t0);
      }
    }
    t = std::max(t_enter, t + 1e-12);
  }
  return INF;
}

double World::clearanceLowerBound(double x, double y) const
{
  if (!grid_)
  {
    return INF;
  }
  const int cx = static_cast<int>(std::floor((x - min_x_) / resolution_));
  const int cy = static_cast<int>(std::floor((y - min_y_) / resolution_));
  if (cx < 0 || cy < 0 || cx >= size_x_ || cy >= size_y_)
  {
    return 0.0;
  }
  return std::max(0.0, edtAt(cx, cy) - std::sqrt(2.0) * resolution_);
}

double World::nearestObstacle(double x, double y, double reach) const
{
  if (shapes_.empty())
  {
    return nearestGridObstacle(x, y, reach);
  }
  double nearest = reach;
  forShapesNear(x - reach, y - reach, x + reach, y + reach,
                [&](unsigned i) { nearest = std::min(nearest, pointToRectangle(x, y, shapes_[i])); });
  return nearest;
}

double World::nearestGridObstacle(double x, double y, double reach) const
{
  if (!grid_)
  {
    return reach;
  }
  const int cx = static_cast<int>(std::floor((x - min_x_) / resolution_));
  const int cy = static_cast<int>(std::floor((y - min_y_) / resolution_));
  if (cx >= 0 && cy >= 0 && cx < size_x_ && cy < size_y_)
  {
    // Quick reject: no obstacle cell is nearer than this to any point of the current cell.
    if (edtAt(cx, cy) - std::sqrt(2.0) * resolution_ >= reach)
    {
      return reach;
    }
  }
  const int x_begin = std::max(0, static_cast<int>(std::floor((x - reach - min_x_) / resolution_)));
  const int x_end = std::min(size_x_ - 1, static_cast<int>(std::floor((x + reach - min_x_) / resolution_)));
  const int y_begin = std::max(0, static_cast<int>(std::floor((y - reach - min_y_) / resolution_)));
  const int y_end = std::min(size_y_ - 1, static_cast<int>(std::floor((y + reach - min_y_) / resolution_)));
  double nearest = reach;
  for (int iy = y_begin; iy <= y_end; ++iy)
  {
    for (int ix = x_begin; ix <= x_end; ++ix)
    {
      if (isObstacleCell(ix, iy))
      {
        nearest =
            std::min(nearest, pointToSquare(x, y, min_x_ + ix * resolution_, min_y_ + iy * resolution_, resolution_));
      }
    }
  }
  return nearest;
}

World loadWorldFile(const std::string& path)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error("cannot read world file '" + path + "': " + e.what());
  }
  try
  {
    if (!root || root.IsNull())
    {
      return World();  // an empty file is an empty world
    }
    if (!root.IsMap())
    {
      throw std::runtime_error("world file '" + path + "' must be a YAML map");
    }
    if (root["image"])
    {
      return loadMapServerYaml(root, path);
    }
    double resolution = 0.01;
    double margin = 1.0;
    std::vector<Wall> walls;
    std::vector<Box> boxes;
    for (const auto& entry : root)
    {
      const std::string key = entry.first.as<std::string>();
      if (key == "resolution")
      {
        resolution = entry.second.as<double>();
      }
      else if (key == "margin")
      {
        margin = entry.second.as<double>();
      }
      else if (key == "walls")
      {
        for (size_t i = 0; i < entry.second.size(); ++i)
        {
          const auto v =
              numberList(entry.second[i], 5, "walls[" + std::to_string(i) + "] ([x0, y0, x1, y1, thickness])");
          if (!(v[4] > 0.0))
          {
            throw std::runtime_error("walls[" + std::to_string(i) + "]: thickness must be > 0");
          }
          walls.push_back({v[0], v[1], v[2], v[3], v[4]});
        }
      }
      else if (key == "boxes")
      {
        for (size_t i = 0; i < entry.second.size(); ++i)
        {
          const auto v =
              numberList(entry.second[i], 5, "boxes[" + std::to_string(i) + "] ([x, y, size_x, size_y, yaw])");
          if (!(v[2] > 0.0) || !(v[3] > 0.0))
          {
            throw std::runtime_error("boxes[" + std::to_string(i) + "]: sizes must be > 0");
          }
          boxes.push_back({v[0], v[1], v[2], v[3], v[4]});
        }
      }
      else
      {
        throw std::runtime_error("unknown key '" + key +
                                 "' (expected image (map_server YAML) or resolution, margin, walls, boxes)");
      }
    }
    if (!(resolution > 0.0) || !std::isfinite(resolution) || !(margin >= 0.0))
    {
      throw std::runtime_error("'resolution' must be > 0 and 'margin' >= 0 (metres)");
    }
    return World::fromShapes(walls, boxes, resolution, margin);
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error("world file '" + path + "': " + e.what());
  }
  catch (const std::runtime_error& e)
  {
    const std::string what = e.what();
    if (what.find(path) != std::string::npos)
    {
      throw;
    }
    throw std::runtime_error("world file '" + path + "': " + what);
  }
}

}  // namespace amigobot_sim
