#include "amigobot_driver/emulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "amigobot_driver/session.h"

namespace amigobot_driver
{
using namespace protocol;

std::vector<WallSegment> squareRoom(double h)
{
  return {{-h, -h, h, -h}, {h, -h, h, h}, {h, h, -h, h}, {-h, h, -h, -h}};
}

std::string formatStateReport(const std::string& name, double wall_time_s, const EmulatorState& state)
{
  constexpr double DEG = 3.14159265358979323846 / 180.0;
  char line[256];
  std::snprintf(line, sizeof(line), "amigobot_emulator_state 1 %s %.6f %.6f %.6f %.6f %.4f %.4f %d %d", name.c_str(),
                wall_time_s, state.true_pose.x, state.true_pose.y, state.true_pose.theta, state.v_mm_s / 1000.0,
                state.w_deg_s * DEG, state.motors_enabled ? 1 : 0,
                state.session == EmulatorState::OPEN && state.link_up ? 1 : 0);
  return line;
}

RobotEmulator::RobotEmulator(EmulatorOptions options) : options_(std::move(options))
{
  auto params = robotParamsForSubtype(options_.subtype);
  if (!params)
  {
    // The emulator may pretend to be something else (to test the driver's refusal); use amigo-sh factors.
    params = robotParamsForSubtype("amigo-sh");
  }
  params_ = *params;
  faults_ = options_.faults;
  state_.true_pose = options_.start_pose;
  raw_pose_ = Pose2D{options_.raw_offset_x_mm, options_.raw_offset_y_mm, 0.0};
  state_.session = faults_.start_open ? EmulatorState::OPEN : EmulatorState::UNSYNCED;
  state_.motors_enabled = faults_.start_open;
  state_.sonar_enabled = faults_.start_open;
  state_.last_sonar_mm.fill(options_.sonar_no_echo_mm);
}

RobotEmulator::~RobotEmulator()
{
  stop();
}

void RobotEmulator::log(const std::string& message)
{
  if (logger_)
  {
    logger_(message);
  }
}

void RobotEmulator::startPty(const std::string& link_path)
{
  pty_path_ = link_path;
  link_ = std::make_unique<PtyEndpoint>(link_path);
  link_->setWriteTimeout(0.02);  // nobody reading: drop bytes like a serial line would
  state_.link_up = true;
  running_ = true;
  thread_ = std::thread(&RobotEmulator::run, this);
}

void RobotEmulator::startTcp(int port)
{
  listener_ = std::make_unique<TcpListener>(port);
  tcp_port_ = listener_->port();
  running_ = true;
  thread_ = std::thread(&RobotEmulator::run, this);
}

void RobotEmulator::stop()
{
  running_ = false;
  if (thread_.joinable())
  {
    thread_.join();
  }
  link_.reset();
  listener_.reset();
}

EmulatorState RobotEmulator::state() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  EmulatorState s = state_;
  s.parser = parser_.stats();
  return s;
}

std::vector<ReceivedCommand> RobotEmulator::commands() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return commands_;
}

void RobotEmulator::clearCommands()
{
  std::lock_guard<std::mutex> lock(mutex_);
  commands_.clear();
}

void RobotEmulator::setFaults(const EmulatorFaults& faults)
{
  std::lock_guard<std::mutex> lock(mutex_);
  faults_ = faults;
}

void RobotEmulator::dropLink(double duration_s)
{
  std::lock_guard<std::mutex> lock(mutex_);
  link_down_until_s_ = monotonicSeconds() + duration_s;
}

void RobotEmulator::closeLink()
{
  if (link_)
  {
    link_.reset();
    ++state_.link_drops;
    log("link dropped");
  }
  state_.link_up = false;
  parser_.reset();
  if (!pty_path_.empty())
  {
    // A cable pull: the robot stays open and keeps its state; the watchdog will halt it.
  }
  else if (state_.session == EmulatorState::OPEN)
  {
    // TCP: like AMRISim, a disconnected client ends its session.
    state_.session = EmulatorState::UNSYNCED;
    state_.motors_enabled = false;
    state_.target_v_mm_s = state_.target_w_deg_s = 0.0;
    ++state_.sessions_closed;
  }
}

void RobotEmulator::openLink(double now)
{
  if (now < link_down_until_s_)
  {
    return;
  }
  if (!pty_path_.empty())
  {
    try
    {
      link_ = std::make_unique<PtyEndpoint>(pty_path_);
      link_->setWriteTimeout(0.02);
      state_.link_up = true;
      log("pty up at " + pty_path_);
    }
    catch (const LinkError& e)
    {
      log(e.what());
    }
  }
  else if (listener_)
  {
    link_ = listener_->accept(0.0);
    if (link_)
    {
      state_.link_up = true;
      state_.session = faults_.start_open ? EmulatorState::OPEN : EmulatorState::UNSYNCED;
      log("tcp client connected");
    }
  }
}

void RobotEmulator::sendPacket(const Bytes& packet)
{
  if (!link_ || faults_.never_answer)
  {
    return;
  }
  ++packet_counter_;
  Bytes out;
  if (faults_.garbage_every > 0 && packet_counter_ % faults_.garbage_every == 0)
  {
    for (int i = 0; i < 7; ++i)
    {
      garbage_seed_ = garbage_seed_ * 1103515245u + 12345u;
      out.push_back(i == 2 ? HEADER1 : static_cast<uint8_t>(garbage_seed_ >> 16));
    }
  }
  out.insert(out.end(), packet.begin(), packet.end());
  if (faults_.corrupt_every > 0 && packet_counter_ % faults_.corrupt_every == 0)
  {
    out.back() ^= 0x01;
  }
  if (faults_.truncate_every > 0 && packet_counter_ % faults_.truncate_every == 0)
  {
    out.resize(out.size() - packet.size() / 2);
  }
  try
  {
    link_->write(out);
    ++state_.packets_sent;
  }
  catch (const LinkError&)
  {
    if (pty_path_.empty())
    {
      closeLink();  // TCP client gone
    }
    // pty with nobody reading: the bytes are lost, as on a real serial line
  }
}

void RobotEmulator::handlePacket(const PacketView& packet, double now)
{
  ++state_.packets_received;
  last_packet_time_s_ = now;
  state_.watchdog_halted = false;
  const auto arg = decodeIntArg(packet);
  commands_.push_back(ReceivedCommand{packet.type, arg.has_value(), arg.value_or(0), now});
  if (commands_.size() > 20000)
  {
    commands_.erase(commands_.begin(), commands_.begin() + 10000);
  }
  if (faults_.never_answer)
  {
    return;
  }
  const bool open = state_.session == EmulatorState::OPEN;
  auto stop_motion = [this] { state_.target_v_mm_s = state_.target_w_deg_s = 0.0; };
  switch (packet.type)
  {
    case SYNC0:
      if (!open)
      {
        sendPacket(encodeBare(SYNC0));
        state_.session = EmulatorState::GOT_SYNC0;
      }
      return;  // when open: PULSE
    case SYNC1:
      if (open)
      {
        return;
      }
      if (state_.session == EmulatorState::SYNCED)
      {
        state_.session = EmulatorState::OPEN;
        ++state_.sessions_opened;
        log("session opened");
        return;
      }
      sendPacket(encodeBare(SYNC1));  // out of sequence: follow the client's number, as AMRISim does
      state_.session = EmulatorState::GOT_SYNC1;
      return;
    case SYNC2:
      if (open)
      {
        state_.session = EmulatorState::UNSYNCED;
        state_.motors_enabled = false;
        state_.sonar_enabled = false;
        stop_motion();
        ++state_.sessions_closed;
        log("session closed");
        return;
      }
      sendPacket(encodeSync2(RobotIdentity{options_.name, "Pioneer", options_.subtype}));
      state_.session = EmulatorState::SYNCED;
      return;
    default:
      break;
  }
  if (!open)
  {
    return;  // the firmware ignores commands outside a session
  }
  const int value = arg.value_or(0);
  switch (packet.type)
  {
    case ENABLE:
      state_.motors_enabled = value != 0;
      break;
    case SONAR:
      state_.sonar_enabled = value != 0;
      break;
    case VEL:
      state_.target_v_mm_s = std::clamp<double>(value, -options_.max_vel_mm_s, options_.max_vel_mm_s);
      break;
    case RVEL:
    case ROTATE:
      state_.target_w_deg_s = std::clamp<double>(value, -options_.max_rot_vel_deg_s, options_.max_rot_vel_deg_s);
      break;
    case VEL2: {
      const auto word = static_cast<uint16_t>(value & 0xFFFF);
      const double right = static_cast<int8_t>(word & 0xFF) * params_.vel2_divisor;
      const double left = static_cast<int8_t>(word >> 8) * params_.vel2_divisor;
      state_.target_v_mm_s = (left + right) / 2.0;
      state_.target_w_deg_s = (right - left) / 2.0 * params_.diff_conv * 180.0 / M_PI;
      break;
    }
    case STOP:
      stop_motion();
      break;
    case ESTOP:
      stop_motion();
      state_.v_mm_s = state_.w_deg_s = 0.0;
      break;
    case SETA:
      if (value > 0)
      {
        options_.trans_accel_mm_s2 = value;
      }
      else if (value < 0)
      {
        options_.trans_decel_mm_s2 = -value;
      }
      break;
    case SETRA:
      if (value > 0)
      {
        options_.rot_accel_deg_s2 = value;
      }
      else if (value < 0)
      {
        options_.rot_decel_deg_s2 = -value;
      }
      break;
    case SETV:
      options_.max_vel_mm_s = std::abs(value);
      break;
    case SETRV:
      options_.max_rot_vel_deg_s = std::abs(value);
      break;
    case SETO:
      raw_pose_ = Pose2D{};
      break;
    case HOSTBAUD:
      if (baudForHostBaudCode(value) > 0 && !pty_path_.empty())
      {
        state_.host_baud = baudForHostBaudCode(value);  // a pty has no real line speed; recorded for tests
      }
      break;
    case CONFIG: {
      ConfigData c;
      c.robot_type = "Pioneer";
      c.subtype = options_.subtype;
      c.serial_number = "EMU";
      c.rot_vel_top = 360;
      c.trans_vel_top = 1500;
      c.rot_accel_top = 300;
      c.trans_accel_top = 1000;
      c.pwm_max = 500;
      c.name = options_.name;
      c.sip_cycle_ms = static_cast<uint8_t>(std::lround(options_.sip_cycle_s * 1000.0));
      c.host_baud = static_cast<uint8_t>(hostBaudCode(state_.host_baud).value_or(0));
      c.front_sonar = 1;
      c.low_battery = 110;
      c.rev_count = 16570;
      c.watchdog_ms = static_cast<uint16_t>(std::lround(options_.watchdog_s * 1000.0));
      c.rot_vel_max = static_cast<uint16_t>(options_.max_rot_vel_deg_s);
      c.trans_vel_max = static_cast<uint16_t>(options_.max_vel_mm_s);
      c.rot_accel = static_cast<uint16_t>(options_.rot_accel_deg_s2);
      c.rot_decel = static_cast<uint16_t>(options_.rot_decel_deg_s2);
      c.trans_accel = static_cast<uint16_t>(options_.trans_accel_mm_s2);
      c.trans_decel = static_cast<uint16_t>(options_.trans_decel_mm_s2);
      c.sonar_cycle_ms = 40;
      c.auto_baud = 2;
      c.ticks_mm = 33;
      c.shutdown_voltage = 105;
      c.firmware_version = "EMU-1.0";
      sendPacket(encodeConfig(c));
      break;
    }
    default:
      break;  // PULSE-like: SOUNDTOG, BUMPSTALL, ENCODER, ... are accepted and ignored
  }
}

uint16_t RobotEmulator::sonarRange(int k) const
{
  const Pose2D& p = state_.true_pose;
  const SonarPose& s = params_.sonar[static_cast<size_t>(k)];
  const double ox = p.x + std::cos(p.theta) * s.x_m - std::sin(p.theta) * s.y_m;
  const double oy = p.y + std::sin(p.theta) * s.x_m + std::cos(p.theta) * s.y_m;
  const double dx = std::cos(p.theta + s.heading_rad);
  const double dy = std::sin(p.theta + s.heading_rad);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& w : options_.walls)
  {
    // Solve o + t d = a + u (b - a), t >= 0, u in [0, 1].
    const double ex = w.x1 - w.x0;
    const double ey = w.y1 - w.y0;
    const double denom = dx * ey - dy * ex;
    if (std::abs(denom) < 1e-12)
    {
      continue;
    }
    const double ax = w.x0 - ox;
    const double ay = w.y0 - oy;
    const double t = (ax * ey - ay * ex) / denom;
    const double u = (ax * dy - ay * dx) / denom;
    if (t >= 0.0 && u >= 0.0 && u <= 1.0)
    {
      best = std::min(best, t);
    }
  }
  const double mm = best * 1000.0 / params_.range_conv_mm;
  return mm >= options_.sonar_no_echo_mm ? options_.sonar_no_echo_mm : static_cast<uint16_t>(std::lround(mm));
}

void RobotEmulator::sendSip()
{
  SipData s;
  const bool moving = state_.v_mm_s != 0.0 || state_.w_deg_s != 0.0;
  s.type = moving ? PACKET_SIP_MOVING : PACKET_SIP_STOPPED;
  s.x = static_cast<uint16_t>(static_cast<int64_t>(std::llround(raw_pose_.x / params_.dist_conv_mm)) & 0xFFFF);
  s.y = static_cast<uint16_t>(static_cast<int64_t>(std::llround(raw_pose_.y / params_.dist_conv_mm)) & 0xFFFF);
  const auto th_units = std::llround(raw_pose_.theta / params_.angle_conv_rad);
  s.theta = static_cast<int16_t>(((th_units % 4096) + 4096) % 4096);
  const double w_rad = state_.w_deg_s * M_PI / 180.0;
  s.left_vel = static_cast<int16_t>(std::lround((state_.v_mm_s - w_rad / params_.diff_conv) / params_.vel_conv_mm_s));
  s.right_vel = static_cast<int16_t>(std::lround((state_.v_mm_s + w_rad / params_.diff_conv) / params_.vel_conv_mm_s));
  s.battery_decivolts = options_.battery_decivolts;
  s.flags = static_cast<uint16_t>((state_.motors_enabled ? 0x1 : 0) | (state_.sonar_enabled ? 0x2 : 0));
  if (state_.sonar_enabled)
  {
    const int n = std::clamp(options_.sonars_per_sip, 0, AMIGOBOT_SONAR_COUNT);
    for (int i = 0; i < n; ++i)
    {
      const int k = next_sonar_;
      next_sonar_ = (next_sonar_ + 1) % AMIGOBOT_SONAR_COUNT;
      const uint16_t range = sonarRange(k);
      s.sonar[static_cast<size_t>(i)] = SonarReading{static_cast<uint8_t>(k), range};
      state_.last_sonar_mm[static_cast<size_t>(k)] = range;
    }
    s.sonar_count = static_cast<uint8_t>(n);
  }
  s.digital_in = 0xFF;
  s.has_battery_x10 = s.has_charge_state = s.has_rot_vel = s.has_fault_flags = true;
  s.battery_x10 = static_cast<uint16_t>(options_.battery_decivolts);
  s.rot_vel_x10 = static_cast<int16_t>(std::lround(state_.w_deg_s * 10.0));
  ++state_.sips_sent;
  sendPacket(encodeSip(s));
}

void RobotEmulator::step(double dt)
{
  const bool can_move = state_.session == EmulatorState::OPEN && state_.motors_enabled && !state_.watchdog_halted;
  const double target_v = can_move ? state_.target_v_mm_s : 0.0;
  const double target_w = can_move ? state_.target_w_deg_s : 0.0;
  auto approach = [dt](double current, double target, double accel, double decel) {
    const bool speeding_up = std::abs(target) > std::abs(current) && current * target >= 0.0;
    const double limit = (speeding_up ? accel : decel) * dt;
    return current + std::clamp(target - current, -limit, limit);
  };
  state_.v_mm_s = approach(state_.v_mm_s, target_v, options_.trans_accel_mm_s2, options_.trans_decel_mm_s2);
  state_.w_deg_s = approach(state_.w_deg_s, target_w, options_.rot_accel_deg_s2, options_.rot_decel_deg_s2);
  const double v = state_.v_mm_s / 1000.0;
  const double w = state_.w_deg_s * M_PI / 180.0;
  // Exact midpoint-heading integration of a unicycle over dt (both poses move the same way).
  auto integrate = [&](Pose2D* p, double scale) {
    const double mid = p->theta + w * dt / 2.0;
    p->x += scale * v * dt * std::cos(mid);
    p->y += scale * v * dt * std::sin(mid);
    p->theta = normalizeAngle(p->theta + w * dt);
  };
  integrate(&state_.true_pose, 1.0);
  integrate(&raw_pose_, 1000.0);
}

void RobotEmulator::run()
{
  double last = monotonicSeconds();
  start_time_s_ = last;
  last_packet_time_s_ = last;
  double next_sip = last + options_.sip_cycle_s;
  uint8_t buffer[512];
  while (running_)
  {
    const double now = monotonicSeconds();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (faults_.drop_link_after_s > 0.0 && !drop_done_ && now - start_time_s_ >= faults_.drop_link_after_s)
      {
        drop_done_ = true;
        link_down_until_s_ = now + faults_.drop_duration_s;
      }
      if (now < link_down_until_s_ && link_)
      {
        closeLink();
      }
      if (!link_)
      {
        openLink(now);
      }
    }
    size_t n = 0;
    if (link_)
    {
      try
      {
        n = link_->read(buffer, sizeof(buffer), 0.005);
      }
      catch (const LinkError& e)
      {
        std::lock_guard<std::mutex> lock(mutex_);
        log(std::string("read: ") + e.what());
        closeLink();
      }
    }
    else
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = monotonicSeconds();
    auto handler = [this, t](const PacketView& p) { handlePacket(p, t); };
    if (n > 0)
    {
      parser_.feed(buffer, n, t, handler);
    }
    else
    {
      parser_.checkTimeout(t, handler);
    }
    if (state_.session == EmulatorState::OPEN && t - last_packet_time_s_ > options_.watchdog_s &&
        !state_.watchdog_halted)
    {
      state_.watchdog_halted = true;
      log("firmware watchdog: no packet for " + std::to_string(options_.watchdog_s) + " s, halting");
    }
    step(t - last);
    last = t;
    if (t >= next_sip)
    {
      next_sip += options_.sip_cycle_s;
      if (next_sip < t)
      {
        next_sip = t + options_.sip_cycle_s;  // fell behind (e.g. the machine was busy): do not burst
      }
      if (state_.session == EmulatorState::OPEN && link_)
      {
        sendSip();
      }
    }
  }
}

}  // namespace amigobot_driver
