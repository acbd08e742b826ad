#include "amigobot_sim/sonar.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace amigobot_sim
{
namespace
{
constexpr double INF = std::numeric_limits<double>::infinity();

// First intersection t >= 0 of the ray t (dx, dy) (unit) with the disc of radius r centred at (cx, cy) relative to
// the ray's origin, or +infinity.
double rayDisc(double dx, double dy, double cx, double cy, double r)
{
  const double along = cx * dx + cy * dy;
  const double across_sq = cx * cx + cy * cy - along * along;
  const double r_sq = r * r;
  if (across_sq > r_sq)
  {
    return INF;
  }
  const double half_chord = std::sqrt(r_sq - across_sq);
  const double t_near = along - half_chord;
  if (t_near >= 0.0)
  {
    return t_near;
  }
  return along + half_chord >= 0.0 ? 0.0 : INF;  // origin inside the disc, or the disc is behind
}

double discInCone(const Cone& cone, const Disc& disc)
{
  const double cx = disc.x - cone.x;
  const double cy = disc.y - cone.y;
  const double centre_sq = cx * cx + cy * cy;
  if (centre_sq <= disc.radius * disc.radius)
  {
    return 0.0;
  }
  // Signed distances of the centre from the edges' lines, positive inside (the cone, under 180 deg, is the
  // intersection of the two half-planes).
  const double inside_right = cone.right_x * cy - cone.right_y * cx;
  const double inside_left = cx * cone.left_y - cy * cone.left_x;
  if (inside_right < -disc.radius || inside_left < -disc.radius)
  {
    return INF;  // wholly beyond one edge's line
  }
  // The distance to the origin restricted to the disc is smallest along the direction of the centre; if that
  // direction is inside the cone it is the answer, otherwise the minimum lies on one of the cone's edges.
  if (inside_right >= 0.0 && inside_left >= 0.0)
  {
    return std::sqrt(centre_sq) - disc.radius;
  }
  return std::min(rayDisc(cone.right_x, cone.right_y, cx, cy, disc.radius),
                  rayDisc(cone.left_x, cone.left_y, cx, cy, disc.radius));
}
}  // namespace

double discInCone(double origin_x, double origin_y, double heading, double half_width, const Disc& disc)
{
  return discInCone(makeCone(origin_x, origin_y, heading, half_width), disc);
}

double sonarEcho(const World& world, const std::vector<Disc>& discs, size_t own_disc, const Pose2D& sensor,
                 const SonarConfig& config)
{
  const double half_width = 0.5 * config.beam_width;
  const Cone cone = makeCone(sensor.x, sensor.y, sensor.theta, half_width);
  double nearest = INF;
  for (size_t i = 0; i < discs.size(); ++i)
  {
    if (i == own_disc)
    {
      continue;
    }
    const Disc& disc = discs[i];
    // Cheap reject before the exact cone test: beyond the range, or no nearer than the best echo so far.
    const double dx = disc.x - sensor.x;
    const double dy = disc.y - sensor.y;
    const double reach = std::min(config.max_range, nearest) + disc.radius;
    if (dx * dx + dy * dy > reach * reach)
    {
      continue;
    }
    nearest = std::min(nearest, discInCone(cone, disc));
  }
  if (world.hasShapes() && !config.grid_rays_on_shapes)
  {
    // The whole cone at once, on the exact rectangles: the continuous limit of the ray fan below.
    nearest = std::min(nearest, world.nearestShapeInCone(cone, std::min(config.max_range, nearest)));
  }
  // Skip the rays when no obstacle can be within reach of the transducer at all (one distance-transform lookup).
  else if (!world.empty() && world.clearanceLowerBound(sensor.x, sensor.y) < std::min(config.max_range, nearest))
  {
    // Symmetric fan of rays including both edges; the minimum over all valid rays (not "the first ray decides").
    // Cast from the axis outward: the axis ray is usually the shortest, and each ray only needs to look as far as
    // the best echo so far.
    const int gaps = std::max(1, static_cast<int>(std::ceil(config.beam_width / config.ray_spacing - 1e-9)));
    const double spacing = config.beam_width / gaps;
    const int middle = gaps / 2;
    for (int k = 0; k <= gaps; ++k)
    {
      const int ray = k % 2 == 0 ? middle - k / 2 : middle + 1 + k / 2;  // middle, middle + 1, middle - 1, ...
      const double angle = sensor.theta - half_width + ray * spacing;
      nearest = std::min(nearest, world.castRay(sensor.x, sensor.y, angle, std::min(config.max_range, nearest)));
    }
  }
  if (nearest > config.max_range)
  {
    return INF;
  }
  return std::max(nearest, config.min_range);
}

}  // namespace amigobot_sim
