# The exogenous unit's broadcast (platoon_broadcaster): the platoon-level functions every robot's
# observer controller needs, and nothing about any single robot's position.
# A controller uses a broadcast only if every per-robot array has one entry per robot of the design, every
# per-function array one per function, `robots` is the design's list in its order and every number is finite;
# otherwise it stops its robot. The cumulative counters (wrap_turns, event_jump_h_total,
# event_heading_change_total) let a controller that missed broadcasts recover the jumps they carried.
std_msgs/Header header           # stamp: time of the poses used; frame_id: the map frame
string shape                     # active shape
float64 path_heading             # b [rad] of the active path segment
geometry_msgs/Point path_point   # a point of the active path line, in the map frame [m]
string[] robots                  # order of theta_bar (the design's robot order)
float64[] theta_bar              # per robot, wrap(theta - b) in (-pi, pi] [rad]
uint32 sequence                  # +1 per broadcast, from 1 at the broadcaster's start
float64[] wrap_theta_bar         # per robot, the multiple of 2 pi the wrap added since the previous broadcast [rad]
float64[] wrap_h                 # the jump of h those wraps caused (H's theta_bar columns times wrap_theta_bar)
float64[] h                      # the platoon functions h_1..h_k
uint32 event_id                  # number of schedule events applied so far
bool event                       # true in the broadcast in which event_id changed
time event_stamp                 # when the latest event took effect (event 0: the first broadcast)
float64[] event_jump_h           # h_after - h_before of the latest event, on the same poses
float64 event_heading_change     # wrap(b_after - b_before) of the latest event [rad]
bool halt                        # true: every controller must stop; halt_reason says why
string halt_reason
# Cumulative counters since the broadcaster started (appended last: older fields keep their place).
int32[] wrap_turns               # per robot, the sum of wrap_theta_bar / (2 pi): the wraps of theta_bar so far
float64[] event_jump_h_total     # per function, the sum of every event's jump of h, net of the 2 pi wraps the
                                 # event caused in theta_bar (those are in wrap_turns)
float64 event_heading_change_total  # the sum of every event's event_heading_change [rad]
# A track (scenario.track; docs/architecture.md, "Curved tracks"). On a track path_heading and path_point are the
# tangent heading and the point at the formation's reference arc length, and theta_bar is every robot's heading
# error to the tangent at its own projection; on a straight path the fields below are all zero / false.
bool on_track
uint32 mode                      # control mode: 0 straight (every shape), m > 0 the design's track_modes[m - 1]
float64 curvature                # kappa at the reference point [1/m]: the mode's curvature
float64 reference_arc_length     # s_ref = mean_j(s_j - p_j) [m], unwrapped (laps accumulate)
float64[] track_curvature        # per robot, the curvature its lane feeds forward at its projection [1/m]
                                 # (laneCurvature: the track's, ramped at joints; the centralised baseline uses
                                 # it, each observer controller finds its own); empty off a track
# The design in force (docs/dropout.md): 0 the design loaded at launch, k > 0 the supervisor's DesignUpdate k.
# robots and every per-robot and per-function array are that design's; a controller switches at the first broadcast
# with a new version (appended last: older fields keep their place).
uint32 design_version
