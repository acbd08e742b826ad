# amigobot_driver parameters (private, ~name). Every value below is the default.
port: /dev/ttyUSB0        # serial device, or host:port / tcp:host[:port] (TCP default port 8101)
baud: 9600                # serial line speed at connection (ARIA's default)
switch_baud: 0            # after CONFIG, HOSTBAUD-switch a serial link to this rate (e.g. 38400); 0 = stay
cmd_vel_timeout: 0.5      # s; no cmd_vel for this long stops the robot (must be > 0)
use_vel2: false           # drive with VEL2 (wheel speeds, 20 mm/s steps) instead of VEL + RVEL
carry_remainder: true     # carry each command's rounding remainder into the next (whole mm/s, deg/s): the mean
                          # sent is the mean asked (docs/amigobot_protocol.md); false only to show the plateau
initial_pose: [0.0, 0.0, 0.0]  # [x m, y m, theta rad] of the robot in map: static map -> <robot>/odom
publish_map_transform: true    # false: a localiser publishes map -> <robot>/odom (initial_pose unused)
map_frame: map
# robot: robot1           # frame prefix; default = the node's namespace without the leading slash
subtype: ""               # force amigo / amigo-sh conversion factors; "" = use the robot's SYNC2 report
                          # (an unknown subtype is refused with a message)
max_linear_speed: 0.0     # m/s; extra clamp below the robot's limit (0 = the robot's CONFIG/params limit)
max_angular_speed: 0.0    # rad/s; same
enable_motors: true       # send ENABLE 1 after connecting (p2os users' "robot does not move")
enable_sonar: true
publish_tf: true          # <robot>/odom -> <robot>/base_link
sync_timeout: 1.0         # s per SYNC reply (ARIA); 5 unanswered SYNCs fail the attempt
link_timeout: 2.0         # s without a SIP = link lost -> reconnect
reconnect_delay: 1.0      # s between connection attempts
battery_warn_voltage: 11.75   # V, diagnostics WARN below
battery_error_voltage: 11.0   # V, diagnostics ERROR below
