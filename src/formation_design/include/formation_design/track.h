// A track: the centre line a formation follows, built from waypoints whose corners are rounded by tangent arcs
// (docs/spec_format.md, "scenario.track"). It is a chain of straights and circular arcs, continuous in position
// and heading, parametrised by arc length s. Points are located on it in Frenet coordinates (s, d): s the arc
// length of the nearest point of the centre line, d the signed lateral offset from it, left of the tangent
// positive.
//
//   Track track = Track::build(spec);                       // throws TrackError
//   TrackPoint p = track.at(s);                              // x, y, heading, curvature at s
//   FrenetPoint f = track.projectNear(x, y, f.s, 0.5);       // follows a moving point, laps accumulate in s
//
// Plain C++17, no ROS, no Eigen.
#ifndef FORMATION_DESIGN_TRACK_H
#define FORMATION_DESIGN_TRACK_H

#include <array>
#include <stdexcept>
#include <vector>

namespace formation_design
{
/// scenario.track as written in a spec: waypoints [m] in the map frame, corners rounded by tangent arcs.
struct TrackSpec
{
  std::vector<std::array<double, 2>> waypoints;
  double corner_radius = 0.0;  ///< [m]; 0 is refused when a corner has a direction change (a unicycle needs an arc)
  bool closed = false;         ///< the last waypoint joins the first (do not repeat the first waypoint at the end)
};

/// One piece of the resolved centre line: a straight or a circular arc, parametrised by arc length.
struct TrackPiece
{
  enum class Kind
  {
    LINE,
    ARC
  };
  Kind kind = Kind::LINE;
  double start_s = 0.0;    ///< arc length at the piece's start [m]
  double length = 0.0;     ///< [m] > 0
  double x = 0.0;          ///< start point [m]
  double y = 0.0;          ///< start point [m]
  double heading = 0.0;    ///< tangent heading at the start [rad], unwrapped along the track (continuous)
  double curvature = 0.0;  ///< 0 for a line; +1/R left turn, -1/R right turn [1/m]
};

/// A point of the centre line: position [m], tangent heading [rad] and curvature [1/m].
struct TrackPoint
{
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
  double curvature = 0.0;
};

/// Frenet coordinates of a point: arc length s of its projection, signed lateral offset d (left of the tangent
/// positive), the tangent heading psi(s) and curvature kappa(s) there. heading and curvature are at(s)'s.
struct FrenetPoint
{
  double s = 0.0;
  double d = 0.0;
  double heading = 0.0;
  double curvature = 0.0;
};

/// A spec that gives no valid track; what() says why (which waypoint or corner, and what would fit).
class TrackError : public std::invalid_argument
{
public:
  using std::invalid_argument::invalid_argument;
};

/// The resolved centre line. Open: s = 0 at the first waypoint, s = length() at the last. Closed: s = 0 where the
/// arc of waypoint 0's corner ends on the segment waypoint 0 -> waypoint 1 (at waypoint 0 itself when that corner
/// does not turn); the track runs in waypoint order.
class Track
{
public:
  Track() = default;

  /// Resolves a spec: each interior corner (and, closed, every corner) becomes a tangent arc of corner_radius.
  /// Throws TrackError with the reason: fewer than 2 waypoints (3 for closed), non-finite numbers, coincident
  /// consecutive waypoints, a corner whose arc does not fit (the tangent lengths R tan(turn/2) of a segment's two
  /// corners exceed the segment), a U-turn (turn of pi), a negative corner radius, or radius 0 at a corner that
  /// turns. Collinear waypoints (no turn) just continue the straight.
  static Track build(const TrackSpec& spec);

  bool empty() const { return pieces_.empty(); }
  double length() const { return length_; }  ///< [m]
  bool closed() const { return closed_; }
  const std::vector<TrackPiece>& pieces() const { return pieces_; }
  /// The sum of the pieces' turns [rad]: 2 pi for a counter-clockwise closed track, -2 pi clockwise.
  double totalTurn() const { return total_turn_; }

  /// The point at arc length s, for any real s. Closed tracks wrap s into [0, length) (several laps, negative s);
  /// the heading stays continuous in s: at(s + length()).heading = at(s).heading + totalTurn(). Open tracks extend
  /// the first/last piece's tangent straight beyond the ends (curvature 0 there). Throws std::logic_error if empty.
  TrackPoint at(double s) const;

  /// Global nearest projection: s in [0, length) for closed tracks; for open tracks s < 0 or s > length() beyond
  /// the ends (projection onto the extended tangents). Ties (a point equidistant from two parts of the track, the
  /// centre of an arc) go to the smaller s. Throws std::logic_error if empty.
  FrenetPoint project(double x, double y) const;

  /// Continuous projection for tracking a moving point: the nearest projection among those with s within
  /// `window` [m] of s_hint (a negative window counts as 0); s is returned unwrapped, near s_hint, so laps
  /// accumulate (two laps later s ~ s0 + 2 length). Ties go to the s nearest s_hint. Throws std::logic_error if
  /// empty.
  FrenetPoint projectNear(double x, double y, double s_hint, double window) const;

  /// The distinct curvature values of the pieces (0 included when any line exists), ascending, deduplicated to
  /// 1e-12.
  std::vector<double> curvatures() const;

private:
  std::vector<TrackPiece> pieces_;
  double length_ = 0.0;
  double total_turn_ = 0.0;
  bool closed_ = false;
};

}  // namespace formation_design

#endif  // FORMATION_DESIGN_TRACK_H
