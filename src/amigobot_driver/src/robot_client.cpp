#include "amigobot_driver/robot_client.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace amigobot_driver
{
const char* linkStateName(LinkState state)
{
  switch (state)
  {
    case LinkState::STOPPED:
      return "stopped";
    case LinkState::CONNECTING:
      return "connecting";
    case LinkState::CONNECTED:
      return "connected";
    case LinkState::WAITING_TO_RECONNECT:
      return "waiting to reconnect";
  }
  return "?";
}

std::string ClientOptions::validate() const
{
  std::ostringstream out;
  PortSpec spec;
  std::string port_error;
  if (!parsePortSpec(port, &spec, &port_error))
  {
    out << port_error << "\n";
  }
  if (!spec.tcp && !isSupportedBaud(baud))
  {
    out << "baud = " << baud << " is invalid: must be 9600, 19200, 38400, 57600 or 115200\n";
  }
  if (!(reconnect_delay_s >= 0.05 && reconnect_delay_s <= 60.0))
  {
    out << "reconnect_delay = " << reconnect_delay_s << " is invalid: must be in [0.05, 60] s\n";
  }
  if (!(tcp_connect_timeout_s >= 0.1 && tcp_connect_timeout_s <= 60.0))
  {
    out << "tcp_connect_timeout = " << tcp_connect_timeout_s << " is invalid: must be in [0.1, 60] s\n";
  }
  if (!(cmd_vel_timeout_s > 0.0 && cmd_vel_timeout_s <= 10.0))
  {
    out << "cmd_vel_timeout = " << cmd_vel_timeout_s
        << " is invalid: must be in (0, 10] s (the robot must stop when its commands stop)\n";
  }
  out << session.validate();
  return out.str();
}

RobotClient::RobotClient(ClientOptions options, ClientCallbacks callbacks, Session::Clock clock)
  : options_(std::move(options)), callbacks_(std::move(callbacks)), clock_(std::move(clock))
{
  const std::string problems = options_.validate();
  if (!problems.empty())
  {
    throw std::invalid_argument(problems);
  }
  std::string error;
  parsePortSpec(options_.port, &port_, &error);
}

RobotClient::~RobotClient()
{
  stop();
}

void RobotClient::log(LogLevel level, const std::string& message)
{
  if (callbacks_.on_log)
  {
    callbacks_.on_log(level, message);
  }
}

void RobotClient::start()
{
  if (thread_.joinable())
  {
    return;
  }
  stop_requested_ = false;
  thread_ = std::thread(&RobotClient::run, this);
}

void RobotClient::stop()
{
  if (!thread_.joinable())
  {
    return;
  }
  {
    std::lock_guard<std::mutex> lock(wait_mutex_);
    stop_requested_ = true;
  }
  wait_cv_.notify_all();
  thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  status_.state = LinkState::STOPPED;
}

void RobotClient::waitFor(double seconds)
{
  std::unique_lock<std::mutex> lock(wait_mutex_);
  wait_cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return stop_requested_.load(); });
}

VelocityCommand RobotClient::command(double linear_m_s, double angular_rad_s)
{
  VelocityCommand result{linear_m_s, angular_rad_s, false};
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!std::isfinite(linear_m_s) || !std::isfinite(angular_rad_s))
    {
      linear_m_s = angular_rad_s = 0.0;
      result = VelocityCommand{0.0, 0.0, true};
    }
    last_command_time_s_ = clock_();
    commanded_linear_ = linear_m_s;
    commanded_angular_ = angular_rad_s;
    motion_active_ = linear_m_s != 0.0 || angular_rad_s != 0.0;
    status_.watchdog_stopped = false;
    session = session_;
  }
  if (session)
  {
    try
    {
      const VelocityCommand applied = session->setVelocity(linear_m_s, angular_rad_s);
      std::lock_guard<std::mutex> lock(mutex_);
      status_.applied = applied;
      result = applied;
    }
    catch (const LinkError& e)
    {
      log(LogLevel::WARN, std::string("velocity command not sent: ") + e.what());
    }
  }
  return result;
}

bool RobotClient::setMotorsEnabled(bool enabled, std::string* message)
{
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    session = session_;
  }
  if (!session)
  {
    *message = "robot not connected";
    return false;
  }
  try
  {
    session->setMotorsEnabled(enabled);
  }
  catch (const LinkError& e)
  {
    *message = e.what();
    return false;
  }
  *message = enabled ? "ENABLE 1 sent" : "ENABLE 0 sent";
  return true;
}

ClientStatus RobotClient::status() const
{
  std::shared_ptr<Session> session;
  ClientStatus s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s = status_;
    session = session_;
    s.command_age_s =
        last_command_time_s_ < 0.0 ? std::numeric_limits<double>::infinity() : clock_() - last_command_time_s_;
  }
  if (session)
  {
    s.link = session->stats();
  }
  return s;
}

void RobotClient::checkWatchdog()
{
  std::shared_ptr<Session> session;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!motion_active_ || clock_() - last_command_time_s_ <= options_.cmd_vel_timeout_s)
    {
      return;
    }
    motion_active_ = false;
    status_.watchdog_stopped = true;
    ++status_.watchdog_stops;
    session = session_;
  }
  log(LogLevel::WARN, "no velocity command for more than cmd_vel_timeout = " +
                          std::to_string(options_.cmd_vel_timeout_s) + " s: stopping the robot");
  if (session)
  {
    const VelocityCommand applied = session->setVelocity(0.0, 0.0);
    std::lock_guard<std::mutex> lock(mutex_);
    status_.applied = applied;
  }
}

void RobotClient::run()
{
  std::string last_logged_error;
  while (!stop_requested_)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      status_.state = LinkState::CONNECTING;
    }
    std::string error;
    std::shared_ptr<Session> session;
    ConnectInfo info;
    try
    {
      session = std::make_shared<Session>(openByteStream(port_, options_.baud, options_.tcp_connect_timeout_s),
                                          options_.session, &stop_requested_, clock_);
      if (!session->connect(&info, &error))
      {
        session.reset();
      }
    }
    catch (const std::exception& e)
    {
      error = e.what();
      session.reset();
    }
    if (!session)
    {
      if (stop_requested_)
      {
        break;
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        status_.state = LinkState::WAITING_TO_RECONNECT;
        status_.last_error = error;
        ++status_.failed_attempts;
      }
      if (error != last_logged_error)
      {
        log(LogLevel::ERROR, error + "; retrying every " + std::to_string(options_.reconnect_delay_s) + " s");
        last_logged_error = error;
      }
      waitFor(options_.reconnect_delay_s);
      continue;
    }
    last_logged_error.clear();
    for (const auto& w : info.warnings)
    {
      log(LogLevel::WARN, w);
    }
    std::ostringstream msg;
    msg << "connected to '" << info.identity.name << "' (" << info.identity.robot_class << " / "
        << info.identity.subtype << ") on " << session->stream().description();
    if (info.baud > 0)
    {
      msg << " at " << info.baud << " baud";
    }
    if (info.closed_stale_session)
    {
      msg << "; closed a session left open by an earlier client";
    }
    if (info.has_config)
    {
      msg << "; CONFIG: firmware " << info.config.firmware_version << ", SIP cycle " << int(info.config.sip_cycle_ms)
          << " ms, watchdog " << info.config.watchdog_ms << " ms, TicksMM " << info.config.ticks_mm << ", RevCount "
          << info.config.rev_count << ", DriftFactor " << info.config.drift_factor;
    }
    msg << "; limits " << info.max_linear_m_s << " m/s, " << info.max_angular_rad_s << " rad/s";
    log(LogLevel::INFO, msg.str());
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!odometry_)
      {
        odometry_ = std::make_unique<OdometryIntegrator>(info.params);
      }
      odometry_->setParams(info.params);
      odometry_->rebase();  // odometry continues from where it was before a reconnection
      odometry_->update(info.first_sip);
      status_.state = LinkState::CONNECTED;
      status_.info = info;
      status_.ever_connected = true;
      ++status_.connections;
      status_.failed_attempts = 0;
      status_.last_error.clear();
      session_ = session;
    }
    if (callbacks_.on_connected)
    {
      callbacks_.on_connected(info);
    }
    try
    {
      if (options_.enable_motors_on_connect)
      {
        session->setMotorsEnabled(true);
      }
      session->setSonarEnabled(options_.enable_sonar);
      // A command that is still fresh (sent while we were reconnecting) is applied; a stale one is not.
      double linear = 0.0;
      double angular = 0.0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (motion_active_ && clock_() - last_command_time_s_ <= options_.cmd_vel_timeout_s)
        {
          linear = commanded_linear_;
          angular = commanded_angular_;
        }
        else
        {
          motion_active_ = false;
        }
      }
      const VelocityCommand applied = session->setVelocity(linear, angular);
      std::lock_guard<std::mutex> lock(mutex_);
      status_.applied = applied;
    }
    catch (const LinkError& e)
    {
      error = e.what();
    }
    auto on_sip = [this](const SipData& sip, double t) {
      std::unique_lock<std::mutex> lock(mutex_);
      odometry_->update(sip);
      const OdometryIntegrator odometry = *odometry_;
      lock.unlock();
      if (callbacks_.on_sip)
      {
        callbacks_.on_sip(sip, odometry, t);
      }
    };
    // Short polls so the watchdog reacts within ~20 ms of cmd_vel_timeout.
    while (!stop_requested_ && error.empty() && session->poll(0.02, on_sip, &error))
    {
      try
      {
        checkWatchdog();
      }
      catch (const LinkError& e)
      {
        error = e.what();
      }
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      session_.reset();
      status_.link = session->stats();
    }
    if (stop_requested_)
    {
      session->close();
      log(LogLevel::INFO, "stopped the robot, disabled its motors and closed the connection");
      break;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      status_.state = LinkState::WAITING_TO_RECONNECT;
      status_.last_error = error;
    }
    log(LogLevel::ERROR, "link lost: " + error + "; reconnecting");
    if (callbacks_.on_disconnected)
    {
      callbacks_.on_disconnected(error);
    }
    session.reset();
    waitFor(std::min(options_.reconnect_delay_s, 0.2));
  }
}

}  // namespace amigobot_driver
