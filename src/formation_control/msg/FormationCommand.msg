# A shape and/or heading change for the platoon_broadcaster (sent by formation_sequencer).
std_msgs/Header header
uint32 command_id   # strictly increasing; each id is applied once
string shape        # empty: keep the current shape
bool set_heading    # false: keep the current heading
float64 heading     # new path heading b [rad]
