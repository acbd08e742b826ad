#include "amigobot_driver/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

namespace amigobot_driver
{
using namespace protocol;

double monotonicSeconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

namespace
{
void sleepSeconds(double s)
{
  std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

template <typename T>
void requireRange(std::ostringstream& out, const char* name, T value, T low, T high, const char* rule)
{
  if (!(value >= low && value <= high))
  {
    out << name << " = " << value << " is invalid: " << rule << "\n";
  }
}
}  // namespace

std::string SessionOptions::validate() const
{
  std::ostringstream out;
  requireRange(out, "sync_timeout", sync_timeout_s, 0.01, 10.0, "must be in [0.01, 10] s");
  requireRange(out, "max_sync_misses", max_sync_misses, 1, 100, "must be in [1, 100]");
  requireRange(out, "max_sync_attempts", max_sync_attempts, 3, 1000, "must be in [3, 1000]");
  requireRange(out, "config_timeout", config_timeout_s, 0.0, 10.0, "must be in [0, 10] s");
  if (switch_baud != 0 && !isSupportedBaud(switch_baud))
  {
    out << "switch_baud = " << switch_baud << " is invalid: must be 0 (off), 9600, 19200, 38400, 57600 or 115200\n";
  }
  if (!subtype_override.empty() && !robotParamsForSubtype(subtype_override))
  {
    out << "subtype = '" << subtype_override << "' is invalid: must be empty (use the robot's report), amigo, "
        << "amigo-sh, amigo-sh-tim3xx or amigo-sh-tim5xx\n";
  }
  requireRange(out, "keepalive_period", keepalive_period_s, 0.05, 1.5,
               "must be in [0.05, 1.5] s (below the firmware watchdog, 2 s by default)");
  requireRange(out, "link_timeout", link_timeout_s, 0.3, 60.0, "must be in [0.3, 60] s (SIPs come every 0.1 s)");
  requireRange(out, "packet_gap_timeout", packet_gap_timeout_s, 0.01, 1.0, "must be in [0.01, 1] s");
  requireRange(out, "max_linear_speed", max_linear_m_s, 0.0, 2.0, "must be in [0, 2] m/s (0 = the robot's limit)");
  requireRange(out, "max_angular_speed", max_angular_rad_s, 0.0, 10.0,
               "must be in [0, 10] rad/s (0 = the robot's limit)");
  return out.str();
}

Session::Session(std::unique_ptr<ByteStream> stream, SessionOptions options, const std::atomic<bool>* cancel,
                 Clock clock)
  : stream_(std::move(stream))
  , options_(std::move(options))
  , cancel_(cancel)
  , clock_(std::move(clock))
  , parser_(options_.packet_gap_timeout_s)
  , vel_rvel_(formation_design::CommandResolution{0.001, M_PI / 180.0, options_.carry_remainder})
  , vel2_left_(options_.carry_remainder)
  , vel2_right_(options_.carry_remainder)
{}

Session::~Session() = default;

void Session::sendLocked(const Bytes& packet)
{
  stream_->write(packet);
  ++commands_sent_;
}

void Session::send(const Bytes& packet)
{
  std::lock_guard<std::mutex> lock(write_mutex_);
  sendLocked(packet);
}

void Session::readInto(double timeout_s)
{
  uint8_t buffer[512];
  const size_t n = stream_->read(buffer, sizeof(buffer), timeout_s);
  const double now = clock_();
  auto handler = [this](const PacketView& p) {
    pending_.push_back(OwnedPacket{p.type, Bytes(p.payload, p.payload + p.size)});
  };
  if (n > 0)
  {
    parser_.feed(buffer, n, now, handler);
  }
  else
  {
    parser_.checkTimeout(now, handler);
  }
}

bool Session::nextPacket(double deadline_s, OwnedPacket* packet)
{
  while (pending_.empty())
  {
    const double remaining = deadline_s - clock_();
    if (remaining <= 0.0 || cancelled())
    {
      return false;
    }
    readInto(std::min(remaining, 0.05));
  }
  *packet = std::move(pending_.front());
  pending_.pop_front();
  return true;
}

void Session::closeAtAllBauds()
{
  // A robot left at another host baud rate (after a HOSTBAUD switch) only hears CLOSE at that rate.
  const int original = stream_->baud();
  for (int baud : {9600, 38400, 115200, 19200, 57600})
  {
    if (stream_->setBaud(baud))
    {
      send(encodeInt(CLOSE, 1));
      sleepSeconds(0.003);
    }
  }
  stream_->setBaud(original);
}

bool Session::connect(ConnectInfo* info, std::string* error)
{
  try
  {
    return connectImpl(info, error);
  }
  catch (const std::exception& e)
  {
    *error = std::string("handshake failed: ") + e.what();
    return false;
  }
}

bool Session::connectImpl(ConnectInfo* info, std::string* error)
{
  *info = ConnectInfo{};
  const std::string where = stream_->description();
  stream_->flushInput();
  parser_.reset();
  pending_.clear();
  int state = 0;
  int misses = 0;
  while (true)
  {
    if (cancelled())
    {
      *error = "connection to " + where + " cancelled";
      return false;
    }
    if (++info->sync_attempts > options_.max_sync_attempts)
    {
      *error = "no stable handshake with the robot on " + where + " after " +
               std::to_string(options_.max_sync_attempts) +
               " SYNC packets (replies out of sequence; noise on the "
               "line or another client talking to the robot?)";
      return false;
    }
    send(encodeBare(static_cast<uint8_t>(state)));
    OwnedPacket packet;
    if (!nextPacket(clock_() + options_.sync_timeout_s, &packet))
    {
      if (cancelled())
      {
        continue;
      }
      ++misses;
      if (misses == 2 && stream_->isSerial())
      {
        closeAtAllBauds();
      }
      if (misses >= options_.max_sync_misses)
      {
        std::ostringstream msg;
        msg << "no robot responding on " << where << ": no reply to SYNC" << state << " (" << misses
            << " unanswered SYNCs of " << options_.sync_timeout_s << " s each";
        if (stream_->isSerial())
        {
          msg << ", " << stream_->baud() << " baud";
        }
        msg << "). Check that the robot is on, the cable or network, and the port/baud parameters";
        *error = msg.str();
        return false;
      }
      state = 0;
      continue;
    }
    if (packet.type == state && state < 2)
    {
      ++state;
      continue;
    }
    if (packet.type == PACKET_SYNC2 && state == 2)
    {
      PacketView view{packet.type, packet.payload.data(), packet.payload.size()};
      if (!decodeSync2(view, &info->identity, error))
      {
        *error = "robot on " + where + ": " + *error;
        return false;
      }
      break;
    }
    if (isStandardSip(packet.type))
    {
      // Still open from an earlier client that never sent CLOSE: close it and start again (ARIA does the same).
      info->closed_stale_session = true;
      send(encodeInt(CLOSE, 1));
      const double until = clock_() + 0.2;
      while (nextPacket(until, &packet))
      {
        if (isStandardSip(packet.type))
        {
          send(encodeInt(CLOSE, 1));
        }
      }
      pending_.clear();
    }
    state = 0;
  }

  std::string select_error;
  std::string warning;
  auto params = selectRobotParams(info->identity.subtype, options_.subtype_override, &select_error, &warning);
  if (!params)
  {
    *error = "robot '" + info->identity.name + "' on " + where + ": " + select_error;
    return false;
  }
  if (!warning.empty())
  {
    info->warnings.push_back(warning);
  }
  info->params = *params;
  params_ = *params;

  sleepSeconds(0.1);  // ARIA waits one cycle before OPEN
  send(encodeInt(OPEN, 1));
  const double open_time = clock_();
  double next_request = open_time;
  bool has_first_sip = false;
  OwnedPacket packet;
  while (clock_() - open_time < options_.config_timeout_s && !cancelled())
  {
    if (clock_() >= next_request)
    {
      send(encodeInt(CONFIG, 1));
      next_request = clock_() + 0.2;
    }
    if (!nextPacket(std::min(next_request, open_time + options_.config_timeout_s), &packet))
    {
      continue;
    }
    if (isStandardSip(packet.type))
    {
      PacketView view{packet.type, packet.payload.data(), packet.payload.size()};
      std::string sip_error;
      has_first_sip = decodeSip(view, &info->first_sip, &sip_error) || has_first_sip;
    }
    if (packet.type == PACKET_CONFIG)
    {
      std::string config_error;
      PacketView view{packet.type, packet.payload.data(), packet.payload.size()};
      if (decodeConfig(view, &info->config, &config_error))
      {
        info->has_config = true;
        break;
      }
      info->warnings.push_back("ignoring a malformed CONFIG packet: " + config_error);
    }
  }
  if (!info->has_config)
  {
    info->warnings.push_back("no CONFIG packet within " + std::to_string(options_.config_timeout_s) +
                             " s of OPEN; using the " + params_.subtype + " defaults for the limits");
  }

  if (stream_->isSerial() && options_.switch_baud > stream_->baud())
  {
    if (!info->has_config || info->config.auto_baud != 2)
    {
      info->warnings.push_back("not switching to " + std::to_string(options_.switch_baud) +
                               " baud: the robot does not report auto-baud (CONFIG AutoBaud != 2)");
    }
    else if (!switchBaud(options_.switch_baud, info))
    {
      info->warnings.push_back("robot did not answer at " + std::to_string(options_.switch_baud) +
                               " baud; staying at " + std::to_string(stream_->baud()));
    }
  }
  info->baud = stream_->baud();
  // The first SIP is the odometry reference; wait for it so no motion can happen before it.
  const double sip_deadline = clock_() + options_.link_timeout_s;
  while (!has_first_sip && nextPacket(sip_deadline, &packet))
  {
    if (isStandardSip(packet.type))
    {
      PacketView view{packet.type, packet.payload.data(), packet.payload.size()};
      std::string sip_error;
      has_first_sip = decodeSip(view, &info->first_sip, &sip_error);
    }
  }
  if (!has_first_sip)
  {
    *error =
        "robot on " + where + " accepted OPEN but sent no SIP within " + std::to_string(options_.link_timeout_s) + " s";
    send(encodeInt(CLOSE, 1));
    return false;
  }

  double max_v = params_.max_vel_mm_s / 1000.0;
  double max_w = params_.max_rot_vel_deg_s * M_PI / 180.0;
  if (info->has_config && info->config.trans_vel_max > 0)
  {
    max_v = std::min(max_v, info->config.trans_vel_max / 1000.0);
  }
  if (info->has_config && info->config.rot_vel_max > 0)
  {
    max_w = std::min(max_w, info->config.rot_vel_max * M_PI / 180.0);
  }
  if (options_.max_linear_m_s > 0.0)
  {
    max_v = std::min(max_v, options_.max_linear_m_s);
  }
  if (options_.max_angular_rad_s > 0.0)
  {
    max_w = std::min(max_w, options_.max_angular_rad_s);
  }
  max_linear_m_s_ = info->max_linear_m_s = max_v;
  max_angular_rad_s_ = info->max_angular_rad_s = max_w;

  pending_.clear();
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    last_sip_s_ = clock_();
  }
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    commanded_ = VelocityCommand{};
    quantizeLocked();  // a zero: the carry starts afresh on this connection
    sendMotionLocked();
  }
  connected_ = true;
  return true;
}

bool Session::switchBaud(int target_baud, ConnectInfo* info)
{
  const int original = stream_->baud();
  const auto code = hostBaudCode(target_baud);
  if (!code)
  {
    return false;
  }
  pending_.clear();
  send(encodeInt(HOSTBAUD, *code));
  sleepSeconds(0.01);
  if (!stream_->setBaud(target_baud))
  {
    return false;
  }
  sleepSeconds(0.01);
  parser_.reset();
  const double deadline = clock_() + 0.9;
  OwnedPacket packet;
  while (clock_() < deadline)
  {
    send(encodeBare(PULSE));
    if (nextPacket(std::min(deadline, clock_() + 0.1), &packet))
    {
      info->baud_switched = true;
      return true;
    }
  }
  stream_->setBaud(original);
  parser_.reset();
  return false;
}

void Session::quantizeLocked()
{
  VelocityCommand& c = commanded_;
  if (options_.use_vel2)
  {
    // Wheel speeds in whole counts of the divisor, each within +-127 (ARIA's +128 wraps) and the speed limit.
    const double divisor = params_.vel2_divisor;
    const long limit = std::min(127L, formation_design::wholeSteps(max_linear_m_s_ * 1000.0, std::max(divisor, 1.0)));
    const double v_mm_s = c.linear_m_s * 1000.0;
    const double dv_mm_s = c.angular_rad_s / params_.diff_conv;
    sent_vel2_left_ = static_cast<int>(vel2_left_.next((v_mm_s - dv_mm_s) / divisor, limit));
    sent_vel2_right_ = static_cast<int>(vel2_right_.next((v_mm_s + dv_mm_s) / divisor, limit));
    c.sent_linear_m_s = (sent_vel2_left_ + sent_vel2_right_) / 2.0 * divisor / 1000.0;
    c.sent_angular_rad_s = (sent_vel2_right_ - sent_vel2_left_) / 2.0 * divisor * params_.diff_conv;
    return;
  }
  const formation_design::QuantizedCommand q =
      vel_rvel_.next(c.linear_m_s, c.angular_rad_s, max_linear_m_s_, max_angular_rad_s_);
  sent_vel_ = static_cast<int>(q.linear_units);
  sent_rvel_ = static_cast<int>(q.angular_units);
  c.sent_linear_m_s = q.linear;
  c.sent_angular_rad_s = q.angular;
}

void Session::sendMotionLocked()
{
  // What quantizeLocked() chose for the last command: a keep-alive repeats it (the carry moves only with commands).
  if (options_.use_vel2)
  {
    const double divisor = params_.vel2_divisor;
    sendLocked(encodeVel2(sent_vel2_left_ * divisor, sent_vel2_right_ * divisor, params_.vel2_divisor));
  }
  else
  {
    sendLocked(encodeInt(VEL, sent_vel_));
    sendLocked(encodeInt(RVEL, sent_rvel_));
  }
  last_motion_send_s_ = clock_();
}

VelocityCommand Session::setVelocity(double linear_m_s, double angular_rad_s)
{
  VelocityCommand c;
  if (!std::isfinite(linear_m_s) || !std::isfinite(angular_rad_s))
  {
    linear_m_s = angular_rad_s = 0.0;  // never forward NaN/Inf; stop instead
    c.clamped = true;
  }
  c.linear_m_s = std::clamp(linear_m_s, -max_linear_m_s_, max_linear_m_s_);
  c.angular_rad_s = std::clamp(angular_rad_s, -max_angular_rad_s_, max_angular_rad_s_);
  c.clamped = c.clamped || c.linear_m_s != linear_m_s || c.angular_rad_s != angular_rad_s;
  std::lock_guard<std::mutex> lock(write_mutex_);
  commanded_ = c;
  quantizeLocked();
  sendMotionLocked();
  return commanded_;
}

void Session::setMotorsEnabled(bool enabled)
{
  send(encodeInt(ENABLE, enabled ? 1 : 0));
}

void Session::setSonarEnabled(bool enabled)
{
  send(encodeInt(SONAR, enabled ? 1 : 0));
}

bool Session::poll(double timeout_s, const SipHandler& on_sip, std::string* error)
{
  const double deadline = clock_() + timeout_s;
  auto handler = [&](const PacketView& p) {
    const double now = clock_();
    if (isStandardSip(p.type))
    {
      SipData sip;
      std::string decode_error;
      const bool ok = decodeSip(p, &sip, &decode_error);
      {
        std::lock_guard<std::mutex> lock(stats_mutex_);
        if (!ok)
        {
          ++stats_.sip_decode_errors;
          return;
        }
        ++stats_.sips;
        last_sip_s_ = now;
        sip_times_.push_back(now);
        while (sip_times_.size() > 2 && now - sip_times_.front() > 2.0)
        {
          sip_times_.pop_front();
        }
      }
      on_sip(sip, now);
    }
    else
    {
      std::lock_guard<std::mutex> lock(stats_mutex_);
      ++stats_.other_packets;
    }
  };
  try
  {
    do
    {
      double wait = std::max(0.0, deadline - clock_());
      {
        std::lock_guard<std::mutex> lock(write_mutex_);
        const double keepalive_due = last_motion_send_s_ + options_.keepalive_period_s - clock_();
        if (keepalive_due <= 0.0)
        {
          sendMotionLocked();  // re-send the current command: keeps the firmware watchdog fed
        }
        else
        {
          wait = std::min(wait, keepalive_due);
        }
      }
      uint8_t buffer[512];
      const size_t n = stream_->read(buffer, sizeof(buffer), wait);
      const double now = clock_();
      if (n > 0)
      {
        parser_.feed(buffer, n, now, handler);
      }
      else
      {
        parser_.checkTimeout(now, handler);
      }
      double silence = 0.0;
      {
        std::lock_guard<std::mutex> lock(stats_mutex_);
        stats_.parser = parser_.stats();
        silence = now - last_sip_s_;
      }
      if (silence > options_.link_timeout_s)
      {
        std::ostringstream msg;
        msg << "no SIP from the robot on " << stream_->description() << " for " << silence << " s (link_timeout "
            << options_.link_timeout_s << " s)";
        *error = msg.str();
        connected_ = false;
        return false;
      }
    } while (clock_() < deadline);
  }
  catch (const LinkError& e)
  {
    *error = e.what();
    connected_ = false;
    return false;
  }
  return true;
}

void Session::close()
{
  if (!connected_)
  {
    return;
  }
  try
  {
    {
      std::lock_guard<std::mutex> lock(write_mutex_);
      commanded_ = VelocityCommand{};
      quantizeLocked();
      sendMotionLocked();
      sendLocked(encodeInt(ENABLE, 0));
    }
    sleepSeconds(0.1);  // ARIA: ENABLE 0, 100 ms, CLOSE
    send(encodeInt(CLOSE, 1));
    sleepSeconds(0.05);
  }
  catch (const LinkError&)
  {
    // The link is already gone; the robot's own watchdog stops it.
  }
  connected_ = false;
}

LinkStats Session::stats() const
{
  std::lock_guard<std::mutex> lock(stats_mutex_);
  LinkStats s = stats_;
  {
    std::lock_guard<std::mutex> wlock(write_mutex_);
    s.commands_sent = commands_sent_;
  }
  const double now = clock_();
  s.last_sip_age_s = now - last_sip_s_;
  if (sip_times_.size() >= 2 && now - sip_times_.back() < 1.0)
  {
    s.sip_rate_hz = static_cast<double>(sip_times_.size() - 1) / (sip_times_.back() - sip_times_.front());
  }
  return s;
}

}  // namespace amigobot_driver
