// Tracks: waypoints with tangent-arc corners, resolved into straights and arcs (formation_design/track.h).
#include <formation_design/track.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

namespace formation_design
{
namespace
{
constexpr double TWO_PI = 2.0 * M_PI;
/// Consecutive waypoints closer than this [m] coincide.
constexpr double COINCIDENT_DISTANCE = 1e-9;
/// A corner turning less than this [rad] does not turn (collinear waypoints).
constexpr double NO_TURN = 1e-10;
/// A corner turning more than pi minus this [rad] is a U-turn.
constexpr double U_TURN_MARGIN = 1e-9;
/// A straight shorter than this [m] between two arcs is left out (the arcs meet); arcs may overrun a segment
/// by this much.
constexpr double LENGTH_TOLERANCE = 1e-9;
/// Distances within this [m] are a tie.
constexpr double TIE_DISTANCE = 1e-12;

std::string text(double value)
{
  std::ostringstream out;
  out << std::setprecision(6) << value;
  return out.str();
}

std::string degrees(double radians)
{
  return text(radians * 180.0 / M_PI) + " deg";
}

/// The point at local arc length ds from a piece's start (any ds: a line extends straight, an arc around its
/// circle).
TrackPoint pointOn(const TrackPiece& piece, double ds)
{
  TrackPoint p;
  p.curvature = piece.curvature;
  p.heading = piece.heading + piece.curvature * ds;
  if (piece.kind == TrackPiece::Kind::LINE || piece.curvature == 0.0)
  {
    p.x = piece.x + std::cos(piece.heading) * ds;
    p.y = piece.y + std::sin(piece.heading) * ds;
    return p;
  }
  // Integrating (cos, sin) of heading + k ds from the start: the circle of radius 1/k tangent at the start.
  const double inverse = 1.0 / piece.curvature;
  p.x = piece.x + inverse * (std::sin(p.heading) - std::sin(piece.heading));
  p.y = piece.y - inverse * (std::cos(p.heading) - std::cos(piece.heading));
  return p;
}

/// The nearest point to (x, y) on a piece restricted to the local arc lengths [lo, hi] (lo may be -inf for a
/// line, hi +inf): its local arc length and distance. Equidistant candidates go to lo.
struct LocalProjection
{
  double ds = 0.0;
  double distance = 0.0;
};

double distanceTo(const TrackPiece& piece, double ds, double x, double y)
{
  const TrackPoint p = pointOn(piece, ds);
  return std::hypot(x - p.x, y - p.y);
}

LocalProjection projectOnPiece(const TrackPiece& piece, double x, double y, double lo, double hi)
{
  double foot = lo;
  bool foot_found = false;
  if (piece.kind == TrackPiece::Kind::LINE || piece.curvature == 0.0)
  {
    const double along = std::cos(piece.heading) * (x - piece.x) + std::sin(piece.heading) * (y - piece.y);
    foot = std::clamp(along, lo, hi);
    foot_found = true;
  }
  else
  {
    const double radius = 1.0 / std::fabs(piece.curvature);
    const double turn_sign = piece.curvature > 0.0 ? 1.0 : -1.0;
    const double cx = piece.x - std::sin(piece.heading) / piece.curvature;
    const double cy = piece.y + std::cos(piece.heading) / piece.curvature;
    // At the centre every point of the arc is equally near: lo.
    if (std::hypot(x - cx, y - cy) > 1e-12 * radius)
    {
      // The angle of the radius to the start point, and how far (in the arc's direction) the point's angle is.
      const double start_angle = piece.heading - turn_sign * M_PI / 2.0;
      double swept = std::remainder(turn_sign * (std::atan2(y - cy, x - cx) - start_angle), TWO_PI);
      if (swept < 0.0)
      {
        swept += TWO_PI;
      }
      const double along = swept * radius;
      if (along >= lo && along <= hi)
      {
        foot = along;
        foot_found = true;
      }
    }
  }
  if (!foot_found)
  {
    // Outside the angular range (or at the centre): the nearer end of the range.
    const double to_lo = distanceTo(piece, lo, x, y);
    const double to_hi = distanceTo(piece, hi, x, y);
    return to_hi < to_lo - TIE_DISTANCE ? LocalProjection{hi, to_hi} : LocalProjection{lo, to_lo};
  }
  return LocalProjection{foot, distanceTo(piece, foot, x, y)};
}

/// The best candidate so far of a projection.
struct Best
{
  bool found = false;
  double s = 0.0;
  double distance = std::numeric_limits<double>::infinity();
  double d = 0.0;
  TrackPoint point;
};

/// Offers the projection onto `piece` (local range [lo, hi], at track arc length s_offset + ds, heading shifted
/// by heading_offset) to `best`; ties go to the s nearer `prefer_s`.
void offer(const TrackPiece& piece, double s_offset, double heading_offset, double lo, double hi, double x, double y,
           double prefer_s, Best* best)
{
  const LocalProjection local = projectOnPiece(piece, x, y, lo, hi);
  const double s = s_offset + local.ds;
  const bool better =
      !best->found || local.distance < best->distance - TIE_DISTANCE ||
      (local.distance <= best->distance + TIE_DISTANCE && std::fabs(s - prefer_s) < std::fabs(best->s - prefer_s));
  if (!better)
  {
    return;
  }
  TrackPoint p = pointOn(piece, local.ds);
  best->found = true;
  best->s = s;
  best->distance = local.distance;
  best->d = std::cos(p.heading) * (y - p.y) - std::sin(p.heading) * (x - p.x);
  p.heading += heading_offset;
  best->point = p;
}

FrenetPoint frenet(const Best& best)
{
  return FrenetPoint{best.s, best.d, best.point.heading, best.point.curvature};
}

void requireTrack(bool empty)
{
  if (empty)
  {
    throw std::logic_error("formation_design::Track: the track is empty (build it with Track::build)");
  }
}
}  // namespace

Track Track::build(const TrackSpec& spec)
{
  const auto& w = spec.waypoints;
  const size_t n = w.size();
  const bool closed = spec.closed;
  if (n < (closed ? 3u : 2u))
  {
    throw TrackError(
        std::string(closed ? "a closed track needs at least 3 waypoints" : "an open track needs at least 2 waypoints") +
        ", got " + std::to_string(n));
  }
  const double radius = spec.corner_radius;
  if (!std::isfinite(radius))
  {
    throw TrackError("corner_radius must be finite");
  }
  if (radius < 0.0)
  {
    throw TrackError("corner_radius must be >= 0, got " + text(radius));
  }
  for (size_t i = 0; i < n; ++i)
  {
    if (!std::isfinite(w[i][0]) || !std::isfinite(w[i][1]))
    {
      throw TrackError("waypoint " + std::to_string(i) + " is not finite");
    }
  }

  // Segment j runs from waypoint j to waypoint j + 1 (closed: the last one back to waypoint 0).
  const size_t segments = closed ? n : n - 1;
  std::vector<double> seg_length(segments);
  std::vector<double> seg_heading(segments);
  for (size_t j = 0; j < segments; ++j)
  {
    const size_t k = (j + 1) % n;
    seg_length[j] = std::hypot(w[k][0] - w[j][0], w[k][1] - w[j][1]);
    if (seg_length[j] < COINCIDENT_DISTANCE)
    {
      throw TrackError(
          "waypoints " + std::to_string(j) + " and " + std::to_string(k) + " coincide" +
          (closed && k == 0 ? " (a closed track joins its last waypoint to the first: do not repeat it)" : ""));
    }
    seg_heading[j] = std::atan2(w[k][1] - w[j][1], w[k][0] - w[j][0]);
  }

  // The corner at waypoint i turns from segment i - 1 to segment i; its arc starts and ends `tangent` from it.
  std::vector<double> turn(n, 0.0);
  std::vector<double> tangent(n, 0.0);
  for (size_t i = closed ? 0 : 1; i < (closed ? n : n - 1); ++i)
  {
    const size_t in = (i + segments - 1) % segments;
    const double t = std::remainder(seg_heading[i] - seg_heading[in], TWO_PI);
    if (std::fabs(t) > M_PI - U_TURN_MARGIN)
    {
      throw TrackError("the track reverses at waypoint " + std::to_string(i) +
                       " (a U-turn, a turn of pi): no arc can round it; add a waypoint to one side");
    }
    if (std::fabs(t) <= NO_TURN)
    {
      continue;  // collinear: the straight continues
    }
    if (radius == 0.0)
    {
      throw TrackError("corner_radius is 0 but the track turns by " + degrees(t) + " at waypoint " + std::to_string(i) +
                       ": a unicycle needs an arc, give corner_radius > 0");
    }
    turn[i] = t;
    tangent[i] = radius * std::tan(std::fabs(t) / 2.0);
  }
  for (size_t j = 0; j < segments; ++j)
  {
    const size_t k = (j + 1) % n;
    if (tangent[j] + tangent[k] > seg_length[j] + LENGTH_TOLERANCE)
    {
      const double largest = seg_length[j] / (std::tan(std::fabs(turn[j]) / 2.0) + std::tan(std::fabs(turn[k]) / 2.0));
      throw TrackError("the corner arcs of radius " + text(radius) + " do not fit on the segment from waypoint " +
                       std::to_string(j) + " to waypoint " + std::to_string(k) + " (length " + text(seg_length[j]) +
                       "): its corners need " + text(tangent[j]) + " + " + text(tangent[k]) +
                       " of it (R tan(turn/2) each); corner_radius at most " + text(largest) + " fits there");
    }
  }

  Track track;
  track.closed_ = closed;
  double s = 0.0;
  double heading = seg_heading[0];  // unwrapped along the track
  for (size_t j = 0; j < segments; ++j)
  {
    const size_t k = (j + 1) % n;
    const double ux = std::cos(seg_heading[j]);
    const double uy = std::sin(seg_heading[j]);
    const double straight = seg_length[j] - tangent[j] - tangent[k];
    if (straight > LENGTH_TOLERANCE)
    {
      if (j > 0 && tangent[j] == 0.0 && !track.pieces_.empty() && track.pieces_.back().kind == TrackPiece::Kind::LINE)
      {
        track.pieces_.back().length += straight;  // collinear waypoint: the same straight
      }
      else
      {
        TrackPiece line;
        line.kind = TrackPiece::Kind::LINE;
        line.start_s = s;
        line.length = straight;
        line.x = w[j][0] + tangent[j] * ux;
        line.y = w[j][1] + tangent[j] * uy;
        line.heading = heading + std::remainder(seg_heading[j] - heading, TWO_PI);
        track.pieces_.push_back(line);
      }
      s += straight;
    }
    if (turn[k] != 0.0)
    {
      TrackPiece arc;
      arc.kind = TrackPiece::Kind::ARC;
      arc.start_s = s;
      arc.length = radius * std::fabs(turn[k]);
      arc.x = w[k][0] - tangent[k] * ux;
      arc.y = w[k][1] - tangent[k] * uy;
      arc.heading = heading + std::remainder(seg_heading[j] - heading, TWO_PI);
      arc.curvature = (turn[k] > 0.0 ? 1.0 : -1.0) / radius;
      track.pieces_.push_back(arc);
      s += arc.length;
      track.total_turn_ += turn[k];
    }
    heading += turn[k] == 0.0 ? std::remainder(seg_heading[k % segments] - heading, TWO_PI) : turn[k];
  }
  track.length_ = s;
  return track;
}

TrackPoint Track::at(double s) const
{
  requireTrack(empty());
  double heading_offset = 0.0;
  if (closed_)
  {
    double laps = std::floor(s / length_);
    s -= laps * length_;
    // A lap's end is the next lap's start: s / length_ rounded just below a whole number of laps, or s less
    // than a rounding error before the seam, lands on s = 0 (not the end of the last piece).
    if (s >= length_ * (1.0 - 1e-14))
    {
      s -= length_;
      laps += 1.0;
    }
    s = std::clamp(s, 0.0, length_);
    heading_offset = laps * total_turn_;
  }
  else if (s < 0.0)
  {
    TrackPiece before = pieces_.front();
    before.kind = TrackPiece::Kind::LINE;
    before.curvature = 0.0;
    return pointOn(before, s);
  }
  else if (s > length_)
  {
    TrackPiece after = pieces_.back();
    const TrackPoint end = pointOn(after, after.length);
    after = TrackPiece{TrackPiece::Kind::LINE, length_, 0.0, end.x, end.y, end.heading, 0.0};
    return pointOn(after, s - length_);
  }
  const auto next = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                                     [](double value, const TrackPiece& piece) { return value < piece.start_s; });
  const TrackPiece& piece = next == pieces_.begin() ? pieces_.front() : *(next - 1);
  TrackPoint p = pointOn(piece, std::min(s - piece.start_s, piece.length));
  p.heading += heading_offset;
  return p;
}

FrenetPoint Track::project(double x, double y) const
{
  requireTrack(empty());
  constexpr double INF = std::numeric_limits<double>::infinity();
  Best best;
  if (!closed_)
  {
    // The tangent before the start; offered first so that ties go to the smaller s.
    TrackPiece before = pieces_.front();
    before.kind = TrackPiece::Kind::LINE;
    before.curvature = 0.0;
    offer(before, 0.0, 0.0, -INF, 0.0, x, y, -INF, &best);
  }
  for (const TrackPiece& piece : pieces_)
  {
    offer(piece, piece.start_s, 0.0, 0.0, piece.length, x, y, -INF, &best);
  }
  if (!closed_)
  {
    const TrackPoint end = pointOn(pieces_.back(), pieces_.back().length);
    const TrackPiece after{TrackPiece::Kind::LINE, length_, 0.0, end.x, end.y, end.heading, 0.0};
    offer(after, length_, 0.0, 0.0, INF, x, y, -INF, &best);
  }
  else if (best.s >= length_)
  {
    // The end of the last piece is s = 0.
    best.s = 0.0;
    best.point = at(0.0);
  }
  return frenet(best);
}

FrenetPoint Track::projectNear(double x, double y, double s_hint, double window) const
{
  requireTrack(empty());
  if (!std::isfinite(s_hint))
  {
    return project(x, y);
  }
  constexpr double INF = std::numeric_limits<double>::infinity();
  // Wider than a lap the window holds every point of the track anyway.
  const double half = std::min(window > 0.0 ? window : 0.0, closed_ ? length_ : INF);
  const double lo = s_hint - half;
  const double hi = s_hint + half;
  Best best;
  const auto offer_windowed = [&](const TrackPiece& piece, double s_offset, double heading_offset, double from,
                                  double to) {
    const double a = std::max(lo, s_offset + from);
    const double b = std::min(hi, s_offset + to);
    if (a <= b)
    {
      offer(piece, s_offset, heading_offset, a - s_offset, b - s_offset, x, y, s_hint, &best);
    }
  };
  if (closed_)
  {
    for (double lap = std::floor(lo / length_); lap <= std::floor(hi / length_); lap += 1.0)
    {
      for (const TrackPiece& piece : pieces_)
      {
        offer_windowed(piece, piece.start_s + lap * length_, lap * total_turn_, 0.0, piece.length);
      }
    }
  }
  else
  {
    TrackPiece before = pieces_.front();
    before.kind = TrackPiece::Kind::LINE;
    before.curvature = 0.0;
    offer_windowed(before, 0.0, 0.0, -INF, 0.0);
    for (const TrackPiece& piece : pieces_)
    {
      offer_windowed(piece, piece.start_s, 0.0, 0.0, piece.length);
    }
    const TrackPoint end = pointOn(pieces_.back(), pieces_.back().length);
    const TrackPiece after{TrackPiece::Kind::LINE, length_, 0.0, end.x, end.y, end.heading, 0.0};
    offer_windowed(after, length_, 0.0, 0.0, INF);
  }
  return frenet(best);
}

std::vector<double> Track::curvatures() const
{
  std::vector<double> values;
  values.reserve(pieces_.size());
  for (const TrackPiece& piece : pieces_)
  {
    values.push_back(piece.curvature);
  }
  std::sort(values.begin(), values.end());
  std::vector<double> distinct;
  for (const double value : values)
  {
    if (distinct.empty() || value - distinct.back() > 1e-12)
    {
      distinct.push_back(value);
    }
  }
  return distinct;
}

}  // namespace formation_design
