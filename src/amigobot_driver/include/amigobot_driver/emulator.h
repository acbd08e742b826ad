// The robot's side of the AmigoBot protocol, for tests and for users without a robot: SYNC/OPEN/CLOSE
// session states, SIPs every cycle, CONFIG, motion commands with unicycle kinematics and acceleration limits,
// the firmware watchdog, sonar ranges against wall segments, and fault injection. Serves one client at a
// time over a pseudo-terminal (symlinked at a path) or a TCP port. No ROS.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "amigobot_driver/byte_stream.h"
#include "amigobot_driver/packet_parser.h"
#include "amigobot_driver/robot_params.h"
#include "amigobot_driver/sip.h"

namespace amigobot_driver
{
struct WallSegment
{
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;  // m, emulator world frame
};

// Four walls of a square room of half-width half_size_m centred on the origin.
std::vector<WallSegment> squareRoom(double half_size_m);

struct EmulatorFaults
{
  bool never_answer = false;       // reads everything, answers nothing (a dead robot or wrong port)
  bool start_open = false;         // starts as if an earlier client had opened it and never closed it
  int corrupt_every = 0;           // flip a checksum bit of every k-th packet sent (0 = off)
  int garbage_every = 0;           // send junk bytes before every k-th packet (0 = off)
  int truncate_every = 0;          // send only the first half of every k-th packet (0 = off)
  double drop_link_after_s = 0.0;  // drop the link once, this long after start (0 = off)
  double drop_duration_s = 0.5;    // how long the link stays down
};

struct EmulatorOptions
{
  std::string subtype = "amigo-sh";  // SYNC2 / CONFIG subtype; sets the conversion factors
  std::string name = "AmigoBotEmulator";
  double sip_cycle_s = 0.1;
  int sonars_per_sip = 4;   // transducers fired per SIP cycle (round-robin)
  double watchdog_s = 2.0;  // firmware watchdog: no packet for this long halts motion
  double trans_accel_mm_s2 = 300.0;
  double trans_decel_mm_s2 = 300.0;
  double rot_accel_deg_s2 = 100.0;
  double rot_decel_deg_s2 = 100.0;
  double max_vel_mm_s = 1000.0;      // CONFIG TransVelMax
  double max_rot_vel_deg_s = 300.0;  // CONFIG RotVelMax
  Pose2D start_pose;                 // true pose in the emulator world
  double raw_offset_x_mm = 0.0;      // initial value of the firmware's position counters (to test the wrap)
  double raw_offset_y_mm = 0.0;
  std::vector<WallSegment> walls;
  uint16_t sonar_no_echo_mm = 5000;  // reported when nothing is within range
  uint8_t battery_decivolts = 130;
  EmulatorFaults faults;
};

struct ReceivedCommand
{
  uint8_t command = 0;
  bool has_int = false;
  int value = 0;
  double time_s = 0.0;  // monotonicSeconds()
};

struct EmulatorState
{
  enum Session
  {
    UNSYNCED = 0,
    GOT_SYNC0 = 1,
    GOT_SYNC1 = 2,
    SYNCED = 3,
    OPEN = 4,
  };
  int session = UNSYNCED;
  bool link_up = false;
  bool motors_enabled = false;
  bool sonar_enabled = false;
  bool watchdog_halted = false;
  double target_v_mm_s = 0.0;
  double target_w_deg_s = 0.0;
  double v_mm_s = 0.0;
  double w_deg_s = 0.0;
  Pose2D true_pose;  // m, rad
  int host_baud = 9600;
  uint64_t packets_received = 0;
  uint64_t packets_sent = 0;
  uint64_t sips_sent = 0;
  uint64_t link_drops = 0;
  uint64_t sessions_opened = 0;
  uint64_t sessions_closed = 0;
  ParserStats parser;
  std::array<uint16_t, AMIGOBOT_SONAR_COUNT> last_sonar_mm{};  // last range sent per transducer
};

// One line of the emulator's true-state report (amigobot_emulator --report-state HOST:PORT sends one UDP datagram of
// it per SIP cycle; docs/deployment.md): what a motion-capture system would see, plus the motor state, so that
// tests can judge a stand-in fleet from the truth, not from the driver's odometry. Fields, space separated:
//   amigobot_emulator_state 1 NAME WALL_TIME_S X_M Y_M THETA_RAD V_M_S W_RAD_S MOTORS_ENABLED SESSION_OPEN
std::string formatStateReport(const std::string& name, double wall_time_s, const EmulatorState& state);

class RobotEmulator
{
public:
  explicit RobotEmulator(EmulatorOptions options);
  RobotEmulator(const RobotEmulator&) = delete;
  RobotEmulator& operator=(const RobotEmulator&) = delete;
  ~RobotEmulator();

  // Creates the pty (slave symlinked at link_path) and starts serving. Throws LinkError.
  void startPty(const std::string& link_path);
  // Listens on 127.0.0.1:port (0 = any free port) and starts serving. Throws LinkError.
  void startTcp(int port);
  void stop();
  int tcpPort() const { return tcp_port_; }

  EmulatorState state() const;
  std::vector<ReceivedCommand> commands() const;
  void clearCommands();
  void setFaults(const EmulatorFaults& faults);
  // Drops the link now for duration_s (pty: the device disappears; TCP: the client is disconnected).
  void dropLink(double duration_s);

  void setLogger(std::function<void(const std::string&)> logger) { logger_ = std::move(logger); }

private:
  void run();
  void openLink(double now);
  void closeLink();
  void handlePacket(const protocol::PacketView& packet, double now);
  void sendPacket(const Bytes& packet);
  void step(double dt);
  void sendSip();
  uint16_t sonarRange(int transducer) const;
  void log(const std::string& message);

  EmulatorOptions options_;
  RobotParams params_;
  std::string pty_path_;
  std::unique_ptr<TcpListener> listener_;
  int tcp_port_ = 0;
  std::unique_ptr<FdStream> link_;
  PacketParser parser_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::function<void(const std::string&)> logger_;

  mutable std::mutex mutex_;  // guards everything below
  EmulatorState state_;
  EmulatorFaults faults_;
  std::vector<ReceivedCommand> commands_;
  Pose2D raw_pose_;  // the firmware's own odometry (mm, rad)
  double last_packet_time_s_ = 0.0;
  double start_time_s_ = 0.0;
  double link_down_until_s_ = 0.0;
  bool drop_done_ = false;
  int next_sonar_ = 0;
  uint64_t packet_counter_ = 0;
  uint32_t garbage_seed_ = 12345;
};

}  // namespace amigobot_driver
