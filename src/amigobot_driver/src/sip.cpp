#include "amigobot_driver/sip.h"

#include <cmath>
#include <cstring>

namespace amigobot_driver
{
using protocol::appendU16;
using protocol::readS16;
using protocol::readU16;

namespace
{
// Bounds-checked little-endian reader over a payload.
class Reader
{
public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  size_t remaining() const { return size_ - pos_; }
  bool u8(uint8_t* v)
  {
    if (remaining() < 1)
    {
      return false;
    }
    *v = data_[pos_++];
    return true;
  }
  bool u16(uint16_t* v)
  {
    if (remaining() < 2)
    {
      return false;
    }
    *v = readU16(data_ + pos_);
    pos_ += 2;
    return true;
  }
  bool s16(int16_t* v)
  {
    uint16_t u = 0;
    if (!u16(&u))
    {
      return false;
    }
    *v = static_cast<int16_t>(u);
    return true;
  }
  bool str(std::string* v)
  {
    const void* nul = std::memchr(data_ + pos_, 0, remaining());
    if (nul == nullptr)
    {
      return false;
    }
    const size_t length = static_cast<size_t>(static_cast<const uint8_t*>(nul) - (data_ + pos_));
    v->assign(reinterpret_cast<const char*>(data_ + pos_), length);
    pos_ += length + 1;
    return true;
  }

private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

void appendString(Bytes* out, const std::string& s)
{
  out->insert(out->end(), s.begin(), s.end());
  out->push_back(0);
}
}  // namespace

bool decodeSip(const protocol::PacketView& packet, SipData* sip, std::string* error)
{
  if (!protocol::isStandardSip(packet.type))
  {
    *error = "packet type 0x" + std::to_string(packet.type) + " is not a standard SIP";
    return false;
  }
  Reader r(packet.payload, packet.size);
  SipData s;
  s.type = packet.type;
  int16_t th = 0;
  uint16_t x = 0;
  uint16_t y = 0;
  if (!r.u16(&x) || !r.u16(&y) || !r.s16(&th) || !r.s16(&s.left_vel) || !r.s16(&s.right_vel) ||
      !r.u8(&s.battery_decivolts) || !r.u16(&s.stall_and_bumpers) || !r.s16(&s.control) || !r.u16(&s.flags) ||
      !r.u8(&s.compass) || !r.u8(&s.sonar_count))
  {
    *error = "SIP too short (" + std::to_string(packet.size) + " payload bytes) for the fixed fields";
    return false;
  }
  s.x = x & 0x7FFF;  // the firmware counter is 16 bits; ARIA uses the low 15
  s.y = y & 0x7FFF;
  s.theta = th;
  if (s.sonar_count > MAX_SONAR_READINGS_PER_SIP || r.remaining() < 3 * static_cast<size_t>(s.sonar_count))
  {
    *error = "SIP announces " + std::to_string(s.sonar_count) + " sonar readings but only " +
             std::to_string(r.remaining()) + " bytes remain";
    return false;
  }
  for (size_t i = 0; i < s.sonar_count; ++i)
  {
    r.u8(&s.sonar[i].transducer);
    r.u16(&s.sonar[i].range);
  }
  if (!r.u8(&s.gripper_state) || !r.u8(&s.analog_port) || !r.u8(&s.analog) || !r.u8(&s.digital_in) ||
      !r.u8(&s.digital_out))
  {
    *error = "SIP too short for the I/O fields after the sonar readings";
    return false;
  }
  s.has_battery_x10 = r.u16(&s.battery_x10);
  s.has_charge_state = s.has_battery_x10 && r.u8(&s.charge_state);
  s.has_rot_vel = s.has_charge_state && r.s16(&s.rot_vel_x10);
  s.has_fault_flags = s.has_rot_vel && r.u16(&s.fault_flags);
  *sip = s;
  return true;
}

Bytes encodeSip(const SipData& s)
{
  Bytes p;
  p.reserve(64 + 3 * s.sonar_count);
  appendU16(&p, s.x);
  appendU16(&p, s.y);
  appendU16(&p, static_cast<uint16_t>(s.theta));
  appendU16(&p, static_cast<uint16_t>(s.left_vel));
  appendU16(&p, static_cast<uint16_t>(s.right_vel));
  p.push_back(s.battery_decivolts);
  appendU16(&p, s.stall_and_bumpers);
  appendU16(&p, static_cast<uint16_t>(s.control));
  appendU16(&p, s.flags);
  p.push_back(s.compass);
  const size_t count = std::min<size_t>(s.sonar_count, MAX_SONAR_READINGS_PER_SIP);
  p.push_back(static_cast<uint8_t>(count));
  for (size_t i = 0; i < count; ++i)
  {
    p.push_back(s.sonar[i].transducer);
    appendU16(&p, s.sonar[i].range);
  }
  p.push_back(s.gripper_state);
  p.push_back(s.analog_port);
  p.push_back(s.analog);
  p.push_back(s.digital_in);
  p.push_back(s.digital_out);
  if (s.has_battery_x10)
  {
    appendU16(&p, s.battery_x10);
    if (s.has_charge_state)
    {
      p.push_back(s.charge_state);
      if (s.has_rot_vel)
      {
        appendU16(&p, static_cast<uint16_t>(s.rot_vel_x10));
        if (s.has_fault_flags)
        {
          appendU16(&p, s.fault_flags);
        }
      }
    }
  }
  return protocol::buildPacket(s.type, p);
}

bool decodeConfig(const protocol::PacketView& packet, ConfigData* config, std::string* error)
{
  if (packet.type != protocol::PACKET_CONFIG)
  {
    *error = "packet is not a CONFIG packet";
    return false;
  }
  Reader r(packet.payload, packet.size);
  ConfigData c;
  bool ok = true;
#define AMIGOBOT_CONFIG_READ_STR(name) ok = ok && r.str(&c.name);
#define AMIGOBOT_CONFIG_READ_U8(name) ok = ok && r.u8(&c.name);
#define AMIGOBOT_CONFIG_READ_U16(name) ok = ok && r.u16(&c.name);
#define AMIGOBOT_CONFIG_READ_S16(name) ok = ok && r.s16(&c.name);
#define AMIGOBOT_CONFIG_READ(kind, name)    \
  AMIGOBOT_CONFIG_READ_##kind(name) if (ok) \
  {                                         \
    ++c.fields_present;                     \
  }
  AMIGOBOT_CONFIG_FIELDS(AMIGOBOT_CONFIG_READ)
#undef AMIGOBOT_CONFIG_READ
#undef AMIGOBOT_CONFIG_READ_STR
#undef AMIGOBOT_CONFIG_READ_U8
#undef AMIGOBOT_CONFIG_READ_U16
#undef AMIGOBOT_CONFIG_READ_S16
  if (c.fields_present < 3)
  {
    *error = "CONFIG packet too short: only " + std::to_string(c.fields_present) + " fields";
    return false;
  }
  *config = c;
  return true;
}

Bytes encodeConfig(const ConfigData& c)
{
  Bytes p;
#define AMIGOBOT_CONFIG_WRITE_STR(name) appendString(&p, c.name);
#define AMIGOBOT_CONFIG_WRITE_U8(name) p.push_back(c.name);
#define AMIGOBOT_CONFIG_WRITE_U16(name) appendU16(&p, c.name);
#define AMIGOBOT_CONFIG_WRITE_S16(name) appendU16(&p, static_cast<uint16_t>(c.name));
#define AMIGOBOT_CONFIG_WRITE(kind, name) AMIGOBOT_CONFIG_WRITE_##kind(name)
  AMIGOBOT_CONFIG_FIELDS(AMIGOBOT_CONFIG_WRITE)
#undef AMIGOBOT_CONFIG_WRITE
#undef AMIGOBOT_CONFIG_WRITE_STR
#undef AMIGOBOT_CONFIG_WRITE_U8
#undef AMIGOBOT_CONFIG_WRITE_U16
#undef AMIGOBOT_CONFIG_WRITE_S16
  return protocol::buildPacket(protocol::PACKET_CONFIG, p);
}

bool decodeSync2(const protocol::PacketView& packet, RobotIdentity* identity, std::string* error)
{
  Reader r(packet.payload, packet.size);
  RobotIdentity id;
  if (packet.type != protocol::PACKET_SYNC2 || !r.str(&id.name) || !r.str(&id.robot_class) || !r.str(&id.subtype))
  {
    *error = "SYNC2 reply does not hold three NUL-terminated strings (name, class, subtype)";
    return false;
  }
  *identity = id;
  return true;
}

Bytes encodeSync2(const RobotIdentity& id)
{
  Bytes p;
  appendString(&p, id.name);
  appendString(&p, id.robot_class);
  appendString(&p, id.subtype);
  return protocol::buildPacket(protocol::PACKET_SYNC2, p);
}

double normalizeAngle(double a)
{
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

namespace
{
// Shortest signed difference between two counters of the given modulus.
int wrappedDelta(int now, int before, int modulus)
{
  int d = (now - before) % modulus;
  if (d >= modulus / 2)
  {
    d -= modulus;
  }
  else if (d < -modulus / 2)
  {
    d += modulus;
  }
  return d;
}
}  // namespace

void OdometryIntegrator::update(const SipData& sip)
{
  if (!has_reference_)
  {
    has_reference_ = true;
    base_ = pose_;
    raw_x_units_ = raw_y_units_ = raw_theta_units_ = 0.0;
  }
  else
  {
    raw_x_units_ += wrappedDelta(sip.x, last_x_, 0x8000);
    raw_y_units_ += wrappedDelta(sip.y, last_y_, 0x8000);
    raw_theta_units_ += wrappedDelta(sip.theta & 0xFFF, last_theta_ & 0xFFF, 4096);
  }
  last_x_ = sip.x;
  last_y_ = sip.y;
  last_theta_ = sip.theta;
  // Robot-frame displacement since the reference, rotated into the odometry frame at the reference.
  // reference heading in the robot's own frame: the THPOS at the reference SIP.
  const double ref_theta = (last_theta_ - raw_theta_units_) * params_.angle_conv_rad;
  const double dx = raw_x_units_ * params_.dist_conv_mm / 1000.0;
  const double dy = raw_y_units_ * params_.dist_conv_mm / 1000.0;
  const double rot = base_.theta - ref_theta;
  pose_.x = base_.x + std::cos(rot) * dx - std::sin(rot) * dy;
  pose_.y = base_.y + std::sin(rot) * dx + std::cos(rot) * dy;
  pose_.theta = normalizeAngle(base_.theta + raw_theta_units_ * params_.angle_conv_rad);
  const double left = sip.left_vel * params_.vel_conv_mm_s;
  const double right = sip.right_vel * params_.vel_conv_mm_s;
  v_m_s_ = (left + right) / 2000.0;
  w_rad_s_ = sip.has_rot_vel ? sip.rot_vel_x10 / 10.0 * M_PI / 180.0 : (right - left) / 2.0 * params_.diff_conv;
}

}  // namespace amigobot_driver
