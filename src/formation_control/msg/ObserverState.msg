# One control step of a robot's observer controller (or, per robot, of the centralised baseline).
std_msgs/Header header
string robot
bool running                 # false: the robot is stopped; status says why
string status
float64[] z                  # observer state (empty for order 0 or the centralised baseline)
float64[] y                  # measurement [theta_bar_i, h_1..h_k]
geometry_msgs/Twist demand   # before the clamps
geometry_msgs/Twist applied  # what reached cmd_vel (with the safety layer: what it applied), integrated by the observer
bool safety_limited          # the safety layer applied less than the controller commanded
bool saturated
uint32 event_id              # latest schedule event seen
uint32 design_version        # the design the controller runs (0: the launch design; docs/dropout.md)
