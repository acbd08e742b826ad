// One connection to one robot: the ARIA-like handshake (SYNC0/1/2, OPEN, CONFIG, optional HOSTBAUD switch),
// recovery from a robot left open by an earlier client, motion commands with keep-alive, and a clean CLOSE.
// Blocking calls on a ByteStream; the clock is injectable (monotonic seconds).
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "amigobot_driver/byte_stream.h"
#include "amigobot_driver/packet_parser.h"
#include "amigobot_driver/robot_params.h"
#include "amigobot_driver/sip.h"

#include <formation_design/command_resolution.h>

namespace amigobot_driver
{
double monotonicSeconds();

struct SessionOptions
{
  double sync_timeout_s = 1.0;        // wait for each SYNC reply (ARIA: 1000 ms)
  int max_sync_misses = 5;            // unanswered SYNCs before giving up (ARIA: 5)
  int max_sync_attempts = 50;         // SYNC packets sent in total before giving up (ARIA: 50)
  double config_timeout_s = 1.0;      // wait for CONFIG after OPEN (ARIA: 1000 ms); optional
  int switch_baud = 0;                // serial only: HOSTBAUD switch to this rate after CONFIG; 0 = stay
  std::string subtype_override;       // force amigo / amigo-sh conversion factors
  double keepalive_period_s = 0.5;    // motion commands are re-sent at least this often (ARIA: 500 ms)
  double link_timeout_s = 2.0;        // no SIP for this long = link lost
  double packet_gap_timeout_s = 0.1;  // inter-byte gap that abandons a partial packet (ARIA: 100 ms)
  bool use_vel2 = false;              // drive with VEL2 (wheel speeds) instead of VEL + RVEL
  // Carry each command's rounding remainder into the next (docs/amigobot_protocol.md, "Command resolution"): the
  // mean sent is the mean asked. Off: each command rounded alone, as ARIA does (for comparison tests only).
  bool carry_remainder = true;
  double max_linear_m_s = 0.0;  // extra clamp below the robot's limit; 0 = the robot's limit
  double max_angular_rad_s = 0.0;

  // Empty if valid, otherwise one message per bad option naming it, its value and the rule.
  std::string validate() const;
};

struct ConnectInfo
{
  RobotIdentity identity;
  RobotParams params;
  bool has_config = false;
  ConfigData config;
  int baud = 0;  // serial line speed after the handshake (0 for TCP)
  int sync_attempts = 0;
  bool closed_stale_session = false;  // the robot was still open from an earlier client
  bool baud_switched = false;
  SipData first_sip;            // the latest SIP seen during the handshake: the odometry reference, before any motion
  double max_linear_m_s = 0.0;  // effective clamps
  double max_angular_rad_s = 0.0;
  std::vector<std::string> warnings;
};

struct LinkStats
{
  ParserStats parser;
  uint64_t sips = 0;
  uint64_t sip_decode_errors = 0;
  uint64_t other_packets = 0;
  uint64_t commands_sent = 0;
  double sip_rate_hz = 0.0;
  double last_sip_age_s = 0.0;
};

struct VelocityCommand
{
  double linear_m_s = 0.0;  // the command after the clamps
  double angular_rad_s = 0.0;
  bool clamped = false;
  double sent_linear_m_s = 0.0;  // what the protocol carried (whole units of VEL / RVEL or VEL2), in SI
  double sent_angular_rad_s = 0.0;
};

class Session
{
public:
  using Clock = std::function<double()>;
  using SipHandler = std::function<void(const SipData&, double receive_time_s)>;

  // cancel (may be null) aborts a blocking handshake when it becomes true.
  Session(std::unique_ptr<ByteStream> stream, SessionOptions options, const std::atomic<bool>* cancel = nullptr,
          Clock clock = monotonicSeconds);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  ~Session();

  // Handshake. False with *error (what failed, on which port, what to check) if the robot cannot be opened.
  bool connect(ConnectInfo* info, std::string* error);
  // Reads and dispatches packets for up to timeout_s, sending keep-alives when due. False with *error when the
  // link is lost (read/write error, or no SIP for link_timeout_s).
  bool poll(double timeout_s, const SipHandler& on_sip, std::string* error);

  // Thread-safe commands (may be called while another thread is in poll()). Throw LinkError on write failure.
  VelocityCommand setVelocity(double linear_m_s, double angular_rad_s);
  void setMotorsEnabled(bool enabled);
  void setSonarEnabled(bool enabled);
  void send(const Bytes& packet);
  // Stops, disables the motors and closes the robot's session (ENABLE 0, CLOSE). Never throws.
  void close();

  bool isConnected() const { return connected_; }
  LinkStats stats() const;
  ByteStream& stream() { return *stream_; }

private:
  struct OwnedPacket
  {
    uint8_t type = 0;
    Bytes payload;
  };
  // Reads until a packet is pending or the deadline passes.
  bool nextPacket(double deadline_s, OwnedPacket* packet);
  void readInto(double timeout_s);
  void sendLocked(const Bytes& packet);
  void sendMotionLocked();
  void closeAtAllBauds();
  bool switchBaud(int target_baud, ConnectInfo* info);
  bool connectImpl(ConnectInfo* info, std::string* error);
  bool cancelled() const { return cancel_ != nullptr && cancel_->load(); }

  std::unique_ptr<ByteStream> stream_;
  SessionOptions options_;
  const std::atomic<bool>* cancel_;
  Clock clock_;
  PacketParser parser_;
  std::deque<OwnedPacket> pending_;
  std::atomic<bool> connected_{false};
  RobotParams params_;
  double max_linear_m_s_ = 0.0;
  double max_angular_rad_s_ = 0.0;

  // Quantises commanded_ into what is sent (with or without remainder carrying); the keep-alive repeats it.
  void quantizeLocked();

  mutable std::mutex write_mutex_;  // guards the write side and the commanded motion
  VelocityCommand commanded_;
  formation_design::CommandQuantizer vel_rvel_;              // VEL [mm/s] + RVEL [deg/s]
  formation_design::RemainderCarry vel2_left_, vel2_right_;  // VEL2 [divisor mm/s] per wheel
  int sent_vel_ = 0, sent_rvel_ = 0, sent_vel2_left_ = 0, sent_vel2_right_ = 0;
  double last_motion_send_s_ = 0.0;
  uint64_t commands_sent_ = 0;

  mutable std::mutex stats_mutex_;
  LinkStats stats_;
  double last_sip_s_ = 0.0;
  std::deque<double> sip_times_;
};

}  // namespace amigobot_driver
