// Robot -> client packets: standard SIP (0x32/0x33), CONFIG (0x20), SYNC2 identity; and the odometry that
// integrates SIP positions (15-bit unwrap). Encoders are used by the emulator and the tests.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "amigobot_driver/protocol.h"
#include "amigobot_driver/robot_params.h"

namespace amigobot_driver
{
struct SonarReading
{
  uint8_t transducer = 0;  // 0..7 on an AmigoBot
  uint16_t range = 0;      // raw units (x RangeConvFactor -> mm)
};

constexpr size_t MAX_SONAR_READINGS_PER_SIP = 32;

// Standard SIP, in raw firmware units (docs/amigobot_protocol.md, "SIP").
struct SipData
{
  uint8_t type = protocol::PACKET_SIP_STOPPED;
  uint16_t x = 0;  // 15 bits, x DistConvFactor -> mm
  uint16_t y = 0;
  int16_t theta = 0;     // x AngleConvFactor -> rad
  int16_t left_vel = 0;  // x VelConvFactor -> mm/s
  int16_t right_vel = 0;
  uint8_t battery_decivolts = 0;
  uint16_t stall_and_bumpers = 0;  // bit0 left stall, bit8 right stall
  int16_t control = 0;
  uint16_t flags = 0;  // bit0 motors enabled, bits1-4 sonar arrays, bit5 e-stop
  uint8_t compass = 0;
  uint8_t sonar_count = 0;
  std::array<SonarReading, MAX_SONAR_READINGS_PER_SIP> sonar{};
  uint8_t gripper_state = 0;
  uint8_t analog_port = 0;
  uint8_t analog = 0;
  uint8_t digital_in = 0;
  uint8_t digital_out = 0;
  // Optional tail (present only if the firmware sent it).
  bool has_battery_x10 = false;
  uint16_t battery_x10 = 0;  // decivolts
  bool has_charge_state = false;
  uint8_t charge_state = 0;
  bool has_rot_vel = false;
  int16_t rot_vel_x10 = 0;  // deg/s x 10
  bool has_fault_flags = false;
  uint16_t fault_flags = 0;

  bool motorsEnabled() const { return flags & 0x1; }
  bool sonarEnabled() const { return flags & 0x1E; }
  bool estopPressed() const { return flags & 0x20; }
  bool leftStalled() const { return stall_and_bumpers & 0x1; }
  bool rightStalled() const { return stall_and_bumpers & 0x100; }
  double batteryVolts() const { return has_battery_x10 ? battery_x10 * 0.1 : battery_decivolts * 0.1; }
};

// Decodes a standard SIP payload; false with *error (naming the field) if it is too short or inconsistent.
bool decodeSip(const protocol::PacketView& packet, SipData* sip, std::string* error);
// Whole packet (header to checksum). Optional fields are written up to the last one present.
Bytes encodeSip(const SipData& sip);

// CONFIG packet fields 1..57 in wire order (ARIA ArRobotConfigPacketReader). X(kind, name).
// clang-format off
#define AMIGOBOT_CONFIG_FIELDS(X) \
  X(STR, robot_type) \
  X(STR, subtype) \
  X(STR, serial_number) \
  X(U8, four_motors) \
  X(U16, rot_vel_top) \
  X(U16, trans_vel_top) \
  X(U16, rot_accel_top) \
  X(U16, trans_accel_top) \
  X(U16, pwm_max) \
  X(STR, name) \
  X(U8, sip_cycle_ms) \
  X(U8, host_baud) \
  X(U8, aux1_baud) \
  X(U16, has_gripper) \
  X(U16, front_sonar) \
  X(U8, rear_sonar) \
  X(U16, low_battery) \
  X(U16, rev_count) \
  X(U16, watchdog_ms) \
  X(U8, normal_mpacs) \
  X(U16, stall_val) \
  X(U16, stall_count) \
  X(U16, joy_vel) \
  X(U16, joy_rot_vel) \
  X(U16, rot_vel_max) \
  X(U16, trans_vel_max) \
  X(U16, rot_accel) \
  X(U16, rot_decel) \
  X(U16, rot_kp) \
  X(U16, rot_kv) \
  X(U16, rot_ki) \
  X(U16, trans_accel) \
  X(U16, trans_decel) \
  X(U16, trans_kp) \
  X(U16, trans_kv) \
  X(U16, trans_ki) \
  X(U8, front_bumps) \
  X(U8, rear_bumps) \
  X(U8, has_charger) \
  X(U8, sonar_cycle_ms) \
  X(U8, auto_baud) \
  X(U8, gyro_type) \
  X(S16, drift_factor) \
  X(U8, aux2_baud) \
  X(U8, aux3_baud) \
  X(U16, ticks_mm) \
  X(U16, shutdown_voltage) \
  X(STR, firmware_version) \
  X(U16, gyro_cw) \
  X(U16, gyro_ccw) \
  X(U8, kinematics_delay_ms) \
  X(U16, lat_vel_top) \
  X(U16, lat_accel_top) \
  X(U16, lat_vel_max) \
  X(U16, lat_accel) \
  X(U16, lat_decel) \
  X(U16, charge_threshold)
// clang-format on

struct ConfigData
{
#define AMIGOBOT_CONFIG_MEMBER_STR(name) std::string name;
#define AMIGOBOT_CONFIG_MEMBER_U8(name) uint8_t name = 0;
#define AMIGOBOT_CONFIG_MEMBER_U16(name) uint16_t name = 0;
#define AMIGOBOT_CONFIG_MEMBER_S16(name) int16_t name = 0;
#define AMIGOBOT_CONFIG_MEMBER(kind, name) AMIGOBOT_CONFIG_MEMBER_##kind(name)
  AMIGOBOT_CONFIG_FIELDS(AMIGOBOT_CONFIG_MEMBER)
#undef AMIGOBOT_CONFIG_MEMBER
#undef AMIGOBOT_CONFIG_MEMBER_STR
#undef AMIGOBOT_CONFIG_MEMBER_U8
#undef AMIGOBOT_CONFIG_MEMBER_U16
#undef AMIGOBOT_CONFIG_MEMBER_S16
  int fields_present = 0;  // firmware may stop early; later fields keep 0
};

// Reads as many fields as the packet holds (at least the three strings); false with *error otherwise.
bool decodeConfig(const protocol::PacketView& packet, ConfigData* config, std::string* error);
Bytes encodeConfig(const ConfigData& config);

// SYNC2 reply: three NUL-terminated strings.
struct RobotIdentity
{
  std::string name;
  std::string robot_class;
  std::string subtype;
};
bool decodeSync2(const protocol::PacketView& packet, RobotIdentity* identity, std::string* error);
Bytes encodeSync2(const RobotIdentity& identity);

struct Pose2D
{
  double x = 0.0;      // m
  double y = 0.0;      // m
  double theta = 0.0;  // rad, (-pi, pi]
};

double normalizeAngle(double angle_rad);

// Integrates SIP positions into an odometry pose. The first SIP after rebase() is the reference: the pose
// continues from where it was (so odometry stays continuous across reconnections and starts at 0,0,0).
// x/y are unwrapped over 15 bits (shortest way round, which also covers ARIA's +-0x1000 rule), theta over 4096.
class OdometryIntegrator
{
public:
  explicit OdometryIntegrator(const RobotParams& params) : params_(params) {}
  void setParams(const RobotParams& params) { params_ = params; }
  void rebase() { has_reference_ = false; }
  void update(const SipData& sip);

  const Pose2D& pose() const { return pose_; }
  double linearVelocity() const { return v_m_s_; }     // m/s
  double angularVelocity() const { return w_rad_s_; }  // rad/s
  // Unwrapped raw position of the robot's own counter [mm] (for tests and diagnostics).
  double rawXmm() const { return raw_x_units_ * params_.dist_conv_mm; }
  double rawYmm() const { return raw_y_units_ * params_.dist_conv_mm; }

private:
  RobotParams params_;
  bool has_reference_ = false;
  uint16_t last_x_ = 0, last_y_ = 0;
  int16_t last_theta_ = 0;
  double raw_x_units_ = 0.0, raw_y_units_ = 0.0, raw_theta_units_ = 0.0;  // unwrapped since the reference
  Pose2D base_;                                                           // odometry pose at the reference SIP
  Pose2D pose_;
  double v_m_s_ = 0.0, w_rad_s_ = 0.0;
};

}  // namespace amigobot_driver
