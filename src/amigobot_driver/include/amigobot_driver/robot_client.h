// The driver's core: keeps one robot connected (open the port, handshake, poll, reconnect after the link
// drops), integrates odometry, applies the cmd_vel watchdog, and closes cleanly. Runs its own I/O thread;
// results come back through callbacks (called from that thread). No ROS.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "amigobot_driver/session.h"

namespace amigobot_driver
{
struct ClientOptions
{
  std::string port = "/dev/ttyUSB0";  // device path, host:port or tcp:host[:port]
  int baud = 9600;                    // serial only (ARIA's default)
  SessionOptions session;
  double reconnect_delay_s = 1.0;  // wait between connection attempts
  double tcp_connect_timeout_s = 2.0;
  double cmd_vel_timeout_s = 0.5;  // no command for this long -> stop
  bool enable_motors_on_connect = true;
  bool enable_sonar = true;

  std::string validate() const;  // empty if valid
};

enum class LinkState
{
  STOPPED,
  CONNECTING,
  CONNECTED,
  WAITING_TO_RECONNECT,
};
const char* linkStateName(LinkState state);

struct ClientStatus
{
  LinkState state = LinkState::STOPPED;
  std::string last_error;
  int connections = 0;      // successful handshakes
  int failed_attempts = 0;  // since the last success
  bool ever_connected = false;
  ConnectInfo info;  // of the current / last connection
  LinkStats link;
  double command_age_s = 0.0;  // since the last command() call; infinity if none
  bool watchdog_stopped = false;
  uint64_t watchdog_stops = 0;
  VelocityCommand applied;  // what the robot was last told
};

enum class LogLevel
{
  INFO,
  WARN,
  ERROR,
};

struct ClientCallbacks
{
  std::function<void(const ConnectInfo&)> on_connected;
  std::function<void(const std::string& reason)> on_disconnected;
  std::function<void(const SipData&, const OdometryIntegrator&, double receive_time_s)> on_sip;
  std::function<void(LogLevel, const std::string&)> on_log;
};

class RobotClient
{
public:
  RobotClient(ClientOptions options, ClientCallbacks callbacks, Session::Clock clock = monotonicSeconds);
  RobotClient(const RobotClient&) = delete;
  RobotClient& operator=(const RobotClient&) = delete;
  ~RobotClient();

  void start();
  // Stops the robot, disables the motors, CLOSEs the robot's session and joins the thread.
  void stop();

  // A velocity command (cmd_vel). Sent at once if connected; NaN/Inf stops the robot. Thread-safe.
  // Returns what was applied (clamped to the robot's limits), or the request if not connected.
  VelocityCommand command(double linear_m_s, double angular_rad_s);
  // ENABLE 1/0. False with *message if not connected.
  bool setMotorsEnabled(bool enabled, std::string* message);

  ClientStatus status() const;

private:
  void run();
  void log(LogLevel level, const std::string& message);
  void waitFor(double seconds);
  void checkWatchdog();

  ClientOptions options_;
  PortSpec port_;
  ClientCallbacks callbacks_;
  Session::Clock clock_;
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
  std::mutex wait_mutex_;
  std::condition_variable wait_cv_;

  mutable std::mutex mutex_;  // guards everything below
  std::shared_ptr<Session> session_;
  ClientStatus status_;
  double last_command_time_s_ = -1.0;
  double commanded_linear_ = 0.0;
  double commanded_angular_ = 0.0;
  bool motion_active_ = false;
  std::unique_ptr<OdometryIntegrator> odometry_;
};

}  // namespace amigobot_driver
