#include <formation_design/design_file.h>
#include <formation_design/track.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace formation_design;

namespace
{
constexpr double TOL = 1e-9;

/// The rounded rectangle of the task: 5 m x 3 m, corners of 1.2 m, counter-clockwise.
TrackSpec roundedRectangle(double radius = 1.2)
{
  TrackSpec spec;
  spec.waypoints = {{-2.5, -1.5}, {2.5, -1.5}, {2.5, 1.5}, {-2.5, 1.5}};
  spec.corner_radius = radius;
  spec.closed = true;
  return spec;
}

/// at(s) moved by d along the left normal.
std::array<double, 2> offsetPoint(const Track& track, double s, double d)
{
  const TrackPoint p = track.at(s);
  return {p.x - d * std::sin(p.heading), p.y + d * std::cos(p.heading)};
}

double angleDifference(double a, double b)
{
  return std::remainder(a - b, 2.0 * M_PI);
}

/// Track::build(spec) throws a TrackError whose message contains `expected`.
void expectTrackError(const TrackSpec& spec, const std::string& expected)
{
  try
  {
    Track::build(spec);
    ADD_FAILURE() << "accepted a track; expected an error containing: " << expected;
  }
  catch (const TrackError& e)
  {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

/// parseFormationBasics(text) throws a DesignFileError whose message contains `expected`.
void expectSpecError(const std::string& text, const std::string& expected)
{
  try
  {
    parseFormationBasics(text);
    ADD_FAILURE() << "accepted:\n" << text << "expected an error containing: " << expected;
  }
  catch (const DesignFileError& e)
  {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Track, RoundedRectangleResolvesIntoAlternatingLinesAndArcs)
{
  const Track track = Track::build(roundedRectangle());
  EXPECT_TRUE(track.closed());
  EXPECT_FALSE(track.empty());
  EXPECT_NEAR(track.length(), 2 * (5 - 2.4) + 2 * (3 - 2.4) + 2 * M_PI * 1.2, TOL);
  EXPECT_NEAR(track.totalTurn(), 2 * M_PI, TOL);
  const auto& pieces = track.pieces();
  ASSERT_EQ(pieces.size(), 8u);
  const double lines[] = {2.6, 0.6, 2.6, 0.6};
  double s = 0.0;
  for (size_t i = 0; i < pieces.size(); ++i)
  {
    const bool arc = i % 2 == 1;
    EXPECT_EQ(pieces[i].kind, arc ? TrackPiece::Kind::ARC : TrackPiece::Kind::LINE) << i;
    EXPECT_NEAR(pieces[i].curvature, arc ? 1 / 1.2 : 0.0, 1e-12) << i;
    EXPECT_NEAR(pieces[i].length, arc ? 1.2 * M_PI / 2 : lines[i / 2], TOL) << i;
    EXPECT_NEAR(pieces[i].start_s, s, TOL) << i;
    EXPECT_NEAR(pieces[i].heading, M_PI / 2 * static_cast<double>(i / 2), TOL) << i;  // unwrapped
    s += pieces[i].length;
  }
  // s = 0 where waypoint 0's arc ends on the first segment.
  const TrackPoint start = track.at(0.0);
  EXPECT_NEAR(start.x, -1.3, TOL);
  EXPECT_NEAR(start.y, -1.5, TOL);
  EXPECT_NEAR(start.heading, 0.0, TOL);
  // The middle of the first arc: 45 deg around the centre (1.3, -0.3).
  const TrackPoint mid = track.at(2.6 + 1.2 * M_PI / 4);
  EXPECT_NEAR(mid.x, 1.3 + 1.2 * std::sqrt(0.5), TOL);
  EXPECT_NEAR(mid.y, -0.3 - 1.2 * std::sqrt(0.5), TOL);
  EXPECT_NEAR(mid.heading, M_PI / 4, TOL);
  EXPECT_NEAR(mid.curvature, 1 / 1.2, 1e-12);
  const std::vector<double> curvatures = track.curvatures();
  ASSERT_EQ(curvatures.size(), 2u);
  EXPECT_EQ(curvatures[0], 0.0);
  EXPECT_NEAR(curvatures[1], 1 / 1.2, 1e-12);
}

TEST(Track, AtIsContinuousAcrossEveryJointAndLap)
{
  const Track track = Track::build(roundedRectangle());
  const double length = track.length();
  const double eps = 1e-10;
  std::vector<double> joints;
  for (const TrackPiece& piece : track.pieces())
  {
    joints.push_back(piece.start_s);
  }
  joints.push_back(length);  // the lap seam
  for (const double s : joints)
  {
    const TrackPoint before = track.at(s - eps);
    const TrackPoint after = track.at(s + eps);
    EXPECT_NEAR(before.x, after.x, TOL) << "s = " << s;
    EXPECT_NEAR(before.y, after.y, TOL) << "s = " << s;
    EXPECT_NEAR(before.heading, after.heading, TOL) << "s = " << s;  // continuous, also across the seam
  }
  // The heading grows by 2 pi per lap; the position wraps.
  EXPECT_NEAR(track.at(length).heading - track.at(0.0).heading, 2 * M_PI, TOL);
  for (const double s : {0.0, 0.7, 3.1, 5.0, 9.9, length - 1e-6})
  {
    for (const double laps : {-2.0, -1.0, 1.0, 3.0})
    {
      const TrackPoint p = track.at(s);
      const TrackPoint q = track.at(s + laps * length);
      EXPECT_NEAR(p.x, q.x, TOL) << s << " " << laps;
      EXPECT_NEAR(p.y, q.y, TOL) << s << " " << laps;
      EXPECT_NEAR(q.heading - p.heading, laps * 2 * M_PI, TOL) << s << " " << laps;
      EXPECT_NEAR(angleDifference(q.heading, p.heading), 0.0, TOL);
      EXPECT_EQ(p.curvature, q.curvature) << s << " " << laps;
    }
  }
  // The heading is the direction of motion: a central difference of the position.
  const double h = 1e-6;
  for (double s = 0.013; s < length; s += 0.19)
  {
    const TrackPoint p = track.at(s);
    const TrackPoint a = track.at(s - h);
    const TrackPoint b = track.at(s + h);
    EXPECT_NEAR((b.x - a.x) / (2 * h), std::cos(p.heading), 1e-6) << s;
    EXPECT_NEAR((b.y - a.y) / (2 * h), std::sin(p.heading), 1e-6) << s;
  }
}

TEST(Track, ProjectInvertsAtPlusALateralOffset)
{
  const Track track = Track::build(roundedRectangle());
  const double length = track.length();
  int on_arcs = 0;
  for (double s = 0.0; s < length; s += 0.0731)
  {
    const TrackPoint p = track.at(s);
    on_arcs += p.curvature != 0.0;
    for (const double d : {-0.6, -0.1, 0.0, 0.25, 0.55})
    {
      const auto point = offsetPoint(track, s, d);
      const FrenetPoint f = track.project(point[0], point[1]);
      EXPECT_GE(f.s, 0.0);
      EXPECT_LT(f.s, length);
      EXPECT_NEAR(std::remainder(f.s - s, length), 0.0, TOL) << "s = " << s << ", d = " << d;
      EXPECT_NEAR(f.d, d, TOL) << "s = " << s << ", d = " << d;
      EXPECT_NEAR(angleDifference(f.heading, p.heading), 0.0, TOL);
      EXPECT_EQ(f.curvature, p.curvature);
    }
  }
  EXPECT_GT(on_arcs, 20);
  // Left of the tangent is positive: inside this counter-clockwise track, on a line and on an arc.
  const FrenetPoint inside = track.project(0.0, -1.0);
  EXPECT_NEAR(inside.s, 1.3, TOL);
  EXPECT_NEAR(inside.d, 0.5, TOL);
  EXPECT_NEAR(track.project(0.0, -2.0).d, -0.5, TOL);
  const FrenetPoint in_arc = track.project(1.3 + 0.6 * std::sqrt(0.5), -0.3 - 0.6 * std::sqrt(0.5));
  EXPECT_NEAR(in_arc.d, 0.6, TOL);
  EXPECT_NEAR(in_arc.s, 2.6 + 1.2 * M_PI / 4, TOL);
  // The centre of an arc (equidistant from the whole arc and from both lines): a valid projection.
  for (const auto& centre : {std::array<double, 2>{1.3, -0.3}, std::array<double, 2>{0.0, 0.0}})
  {
    const FrenetPoint f = track.project(centre[0], centre[1]);
    ASSERT_TRUE(std::isfinite(f.s) && std::isfinite(f.d));
    const auto back = offsetPoint(track, f.s, f.d);
    EXPECT_NEAR(back[0], centre[0], TOL);
    EXPECT_NEAR(back[1], centre[1], TOL);
    EXPECT_NEAR(f.d, centre[0] == 0.0 ? 1.5 : 1.2, TOL);
  }
  // Exactly on a joint: the joint itself.
  const double joint = track.pieces()[2].start_s;
  const auto on_joint = offsetPoint(track, joint, 0.3);
  EXPECT_NEAR(track.project(on_joint[0], on_joint[1]).s, joint, TOL);
  EXPECT_NEAR(track.project(on_joint[0], on_joint[1]).d, 0.3, TOL);
}

TEST(Track, ProjectNearFollowsAMovingPointOverLaps)
{
  const Track track = Track::build(roundedRectangle());
  const double length = track.length();
  const double s0 = 0.3;
  FrenetPoint f = track.project(offsetPoint(track, s0, 0.0)[0], offsetPoint(track, s0, 0.0)[1]);
  ASSERT_NEAR(f.s, s0, TOL);
  int steps = 0;
  for (double s = s0; s <= s0 + 2.5 * length; s += 0.05, ++steps)
  {
    const double d = 0.4 * std::sin(0.37 * steps);
    const auto point = offsetPoint(track, s, d);
    const FrenetPoint previous = f;
    f = track.projectNear(point[0], point[1], previous.s, 0.5);
    ASSERT_NEAR(f.s, s, TOL) << "step " << steps;  // unwrapped: laps accumulate
    ASSERT_NEAR(f.d, d, TOL) << "step " << steps;
    // The heading is continuous too (unwrapped with the laps), and it is at(s)'s.
    ASSERT_LT(std::fabs(f.heading - previous.heading), 0.05 / 1.2 + TOL) << "step " << steps;
    ASSERT_NEAR(f.heading, track.at(s).heading, TOL);
  }
  EXPECT_NEAR(f.s, s0 + 2.5 * length, 0.05 + TOL);
  EXPECT_NEAR(f.heading - track.at(s0).heading, 2 * M_PI * 2.5, 0.05);
  // Backwards past s = 0: negative s.
  const auto behind = offsetPoint(track, -0.2, 0.1);
  EXPECT_NEAR(track.projectNear(behind[0], behind[1], 0.1, 0.5).s, -0.2, TOL);
  // The window keeps the projection near the hint although another part of the track is nearer: a point
  // near the bottom straight, the hint on the top straight (s = 6.97 .. 9.57).
  const FrenetPoint windowed = track.projectNear(0.0, -1.4, 8.0, 0.5);
  EXPECT_GE(windowed.s, 7.5 - TOL);
  EXPECT_LE(windowed.s, 8.5 + TOL);
  const auto back = offsetPoint(track, windowed.s, windowed.d);
  EXPECT_NEAR(back[0], 0.0, TOL);
  EXPECT_NEAR(back[1], -1.4, TOL);
  // A window of a lap or more is the global projection, unwrapped near the hint.
  EXPECT_NEAR(track.projectNear(0.0, -1.4, 8.0 + 3 * length, 100.0).s, 1.3 + 3 * length, TOL);
  EXPECT_NEAR(track.projectNear(0.0, -1.4, 8.0, 0.0).s, 8.0, TOL);
}

TEST(Track, ClockwiseTrackTurnsRight)
{
  TrackSpec spec = roundedRectangle();
  spec.waypoints = {{-2.5, 1.5}, {2.5, 1.5}, {2.5, -1.5}, {-2.5, -1.5}};
  const Track track = Track::build(spec);
  EXPECT_NEAR(track.length(), Track::build(roundedRectangle()).length(), TOL);
  EXPECT_NEAR(track.totalTurn(), -2 * M_PI, TOL);
  const std::vector<double> curvatures = track.curvatures();
  ASSERT_EQ(curvatures.size(), 2u);
  EXPECT_NEAR(curvatures[0], -1 / 1.2, 1e-12);
  EXPECT_EQ(curvatures[1], 0.0);
  EXPECT_NEAR(track.at(track.length()).heading - track.at(0.0).heading, -2 * M_PI, TOL);
  // Inside is to the right now.
  EXPECT_NEAR(track.project(0.0, 1.0).d, -0.5, TOL);
  EXPECT_NEAR(track.project(1.3 + 0.6 * std::sqrt(0.5), 0.3 + 0.6 * std::sqrt(0.5)).d, -0.6, TOL);
  for (double s = 0.05; s < track.length(); s += 0.3)
  {
    const auto point = offsetPoint(track, s, -0.45);
    const FrenetPoint f = track.project(point[0], point[1]);
    EXPECT_NEAR(f.s, s, TOL);
    EXPECT_NEAR(f.d, -0.45, TOL);
  }
}

TEST(Track, OpenTrackExtendsItsEndTangents)
{
  TrackSpec spec;
  spec.waypoints = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 3.0}};
  spec.corner_radius = 1.0;
  const Track track = Track::build(spec);
  EXPECT_FALSE(track.closed());
  ASSERT_EQ(track.pieces().size(), 3u);
  EXPECT_NEAR(track.length(), 3.0 + M_PI / 2 + 2.0, TOL);
  const TrackPoint before = track.at(-1.0);
  EXPECT_NEAR(before.x, -1.0, TOL);
  EXPECT_NEAR(before.y, 0.0, TOL);
  EXPECT_NEAR(before.heading, 0.0, TOL);
  EXPECT_EQ(before.curvature, 0.0);
  const TrackPoint end = track.at(track.length());
  EXPECT_NEAR(end.x, 4.0, TOL);
  EXPECT_NEAR(end.y, 3.0, TOL);
  const TrackPoint after = track.at(track.length() + 1.5);
  EXPECT_NEAR(after.x, 4.0, TOL);
  EXPECT_NEAR(after.y, 4.5, TOL);
  EXPECT_NEAR(after.heading, M_PI / 2, TOL);
  EXPECT_EQ(after.curvature, 0.0);
  // Beyond the ends the projection continues on the tangents: s < 0 and s > length.
  const FrenetPoint start_side = track.project(-2.0, 0.3);
  EXPECT_NEAR(start_side.s, -2.0, TOL);
  EXPECT_NEAR(start_side.d, 0.3, TOL);
  const FrenetPoint end_side = track.project(4.2, 5.0);
  EXPECT_NEAR(end_side.s, track.length() + 2.0, TOL);
  EXPECT_NEAR(end_side.d, -0.2, TOL);
  EXPECT_NEAR(track.projectNear(4.2, 5.0, track.length(), 3.0).s, track.length() + 2.0, TOL);
  EXPECT_NEAR(track.projectNear(-2.0, 0.3, 0.0, 1.0).s, -1.0, TOL);  // the window's edge
  for (double s = -1.0; s < track.length() + 1.0; s += 0.1)
  {
    const auto point = offsetPoint(track, s, 0.35);
    EXPECT_NEAR(track.project(point[0], point[1]).s, s, TOL);
    EXPECT_NEAR(track.project(point[0], point[1]).d, 0.35, TOL);
  }

  // Collinear waypoints continue the straight; radius 0 is fine without a turn.
  TrackSpec straight;
  straight.waypoints = {{0.0, 0.0}, {1.0, 1.0}, {3.0, 3.0}};
  const Track line = Track::build(straight);
  ASSERT_EQ(line.pieces().size(), 1u);
  EXPECT_NEAR(line.length(), 3.0 * std::sqrt(2.0), TOL);
  EXPECT_EQ(line.curvatures(), std::vector<double>{0.0});
  // Two arcs that exactly fill their segment meet without a straight between them.
  TrackSpec s_bend;
  s_bend.waypoints = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}, {4.0, 2.0}};
  s_bend.corner_radius = 1.0;
  const Track bend = Track::build(s_bend);
  ASSERT_EQ(bend.pieces().size(), 4u);
  EXPECT_EQ(bend.pieces()[1].kind, TrackPiece::Kind::ARC);
  EXPECT_EQ(bend.pieces()[2].kind, TrackPiece::Kind::ARC);
  EXPECT_EQ(bend.curvatures(), (std::vector<double>{-1.0, 0.0, 1.0}));
  EXPECT_NEAR(bend.at(bend.pieces()[2].start_s - 1e-10).y, bend.at(bend.pieces()[2].start_s + 1e-10).y, TOL);
}

TEST(Track, BadGeometryIsRefusedWithTheReason)
{
  expectTrackError(roundedRectangle(1.6), "do not fit on the segment from waypoint 1 to waypoint 2 (length 3)");
  expectTrackError(roundedRectangle(1.6), "corner_radius at most 1.5 fits");
  EXPECT_NO_THROW(Track::build(roundedRectangle(1.5)));  // the short sides become two half circles
  EXPECT_EQ(Track::build(roundedRectangle(1.5)).pieces().size(), 6u);
  expectTrackError(roundedRectangle(-0.1), "corner_radius must be >= 0");
  expectTrackError(roundedRectangle(0.0), "corner_radius is 0 but the track turns by 90 deg at waypoint 0");
  TrackSpec spec = roundedRectangle();
  spec.waypoints[2] = {2.5, -1.5};
  expectTrackError(spec, "waypoints 1 and 2 coincide");
  spec = roundedRectangle();
  spec.waypoints.push_back(spec.waypoints[0]);
  expectTrackError(spec, "waypoints 4 and 0 coincide (a closed track joins its last waypoint to the first");
  spec = roundedRectangle();
  spec.waypoints.resize(2);
  expectTrackError(spec, "a closed track needs at least 3 waypoints, got 2");
  spec.closed = false;
  spec.waypoints.resize(1);
  expectTrackError(spec, "an open track needs at least 2 waypoints, got 1");
  spec.waypoints = {{0.0, 0.0}, {2.0, 0.0}, {1.0, 0.0}};
  spec.corner_radius = 0.2;
  expectTrackError(spec, "reverses at waypoint 1 (a U-turn");
  spec.waypoints = {{0.0, 0.0}, {2.0, 0.0}, {NAN, 1.0}};
  expectTrackError(spec, "waypoint 2 is not finite");
  spec = roundedRectangle(INFINITY);
  expectTrackError(spec, "corner_radius must be finite");
  EXPECT_THROW(Track().at(0.0), std::logic_error);
  EXPECT_TRUE(Track().empty());
}

TEST(Track, SpecKeyIsParsedAndCheckedWithItsKeyPath)
{
  const std::string head = "robots: [a]\nscenario:\n";
  const FormationBasics basics = parseFormationBasics(
      head +
      "  schedule: [{t: 0, shape: line}]\n  track:\n    waypoints: [[-2.5, -1.5], [2.5, -1.5], [2.5, 1.5], "
      "[-2.5, 1.5]]\n    corner_radius: 1.2\n    closed: true\n");
  ASSERT_TRUE(basics.scenario.track.has_value());
  EXPECT_EQ(basics.scenario.track->waypoints.size(), 4u);
  EXPECT_EQ(basics.scenario.track->waypoints[2][1], 1.5);
  EXPECT_EQ(basics.scenario.track->corner_radius, 1.2);
  EXPECT_TRUE(basics.scenario.track->closed);
  // Defaults: radius 0, open.
  const FormationBasics open = parseFormationBasics(head + "  track: {waypoints: [[0, 0], [3, 0]]}\n");
  ASSERT_TRUE(open.scenario.track.has_value());
  EXPECT_EQ(open.scenario.track->corner_radius, 0.0);
  EXPECT_FALSE(open.scenario.track->closed);
  // Without a track: none, and heading events stay valid.
  const FormationBasics plain = parseFormationBasics(head + "  schedule: [{t: 0, heading: 0.5}]\n");
  EXPECT_FALSE(plain.scenario.track.has_value());

  const std::string track = "  track: {waypoints: [[0, 0], [3, 0], [3, 2]], corner_radius: 0.5";
  EXPECT_NO_THROW(parseFormationBasics(head + track + "}\n"));
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3]], corner_radius: 0.5}\n",
                  "'scenario.track.waypoints[2]': expected [x, y]");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3, .nan]]}\n",
                  "'scenario.track.waypoints[2][1]': must be finite");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3, x]]}\n",
                  "'scenario.track.waypoints[2][1]': expected a number");
  expectSpecError(head + "  track: {corner_radius: 0.5}\n", "'scenario.track.waypoints': missing");
  expectSpecError(head + "  track: {waypoints: {a: 1}}\n", "'scenario.track.waypoints': expected a list");
  expectSpecError(head + "  track: [[0, 0], [3, 0]]\n", "'scenario.track': expected a map");
  expectSpecError(head + track + ", radius: 1}\n", "'scenario.track.radius': unknown key");
  expectSpecError(head + track + ", closed: maybe}\n", "'scenario.track.closed': expected true or false");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3, 2]], corner_radius: -1}\n",
                  "'scenario.track.corner_radius': must be >= 0");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3, 2]], corner_radius: 2.5}\n",
                  "'scenario.track': the corner arcs of radius 2.5 do not fit");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3, 2]]}\n", "'scenario.track': corner_radius is 0");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [3, 0], [3, 2]], corner_radius: 1, closed: true}\n",
                  "'scenario.track': the corner arcs of radius 1 do not fit on the segment from waypoint 0");
  expectSpecError(head + "  track: {waypoints: [[0, 0], [0, 0]]}\n", "'scenario.track': waypoints 0 and 1 coincide");
  expectSpecError(head + "  schedule: [{t: 0, shape: line}, {t: 5, shape: wedge, heading: 0.5}]\n" + track + "}\n",
                  "'scenario.schedule[1].heading': a heading event has no meaning on a track (the track gives the "
                  "heading); remove `heading` or the track");
  expectSpecError(head + track + "}\n  schedule: [{t: 0, heading: 0.5}]\n", "'scenario.schedule[0].heading'");
}
