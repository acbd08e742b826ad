# A new formation design from the supervisor (formation_supervisor), on the latched /platoon/design topic
# (docs/dropout.md). Every controller validates it against itself and switches at the first broadcast whose
# design_version is this version; the broadcaster switches its platoon functions in that same broadcast.
std_msgs/Header header       # stamp: when the supervisor published it
uint32 version               # > 0, increasing by one per design; 0 is the design loaded at launch
string[] robots              # the robots of this design, in the team's order (a subset of the team)
string[] team                # every robot of the formation (the launch design's robots)
string rule                  # how the spec was reduced: keep_slots | close_ranks
string reason                # why: e.g. "robot3 lost: pose stale for 1.01 s (loss_timeout 1 s)"
time detected                # when the change that asked for this design was detected (latency measurement)
float64 design_seconds       # [s] the redesign's own time (reduce, design, verify, write)
string design_yaml           # the whole design file (docs/design_file.md), read with the one design reader
