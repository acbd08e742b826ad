// SIP / CONFIG / SYNC2 decoding, 15-bit unwrapping, odometry, subtype selection.
#include <gtest/gtest.h>

#include <cmath>

#include "amigobot_driver/robot_params.h"
#include "amigobot_driver/sip.h"
#include "test_helpers.h"

namespace amigobot_driver
{
using namespace protocol;
using test::hex;
using test::toHex;

namespace
{
const char* SIP_HEX =
    "FA FB 28 32 E8 03 F4 01 00 04 C8 00 C8 00 7D 00 00 00 00 03 00 00 02 00 F4 01 01 A0 0F 00 00 00 FF FF 7D 00 "
    "00 00 00 00 00 E3 6B";

PacketView viewOf(const Bytes& packet)
{
  return PacketView{packet[3], packet.data() + 4, packet.size() - 6};
}

SipData sipAt(uint16_t x, uint16_t y, int16_t theta)
{
  SipData s;
  s.x = x;
  s.y = y;
  s.theta = theta;
  return s;
}
}  // namespace

TEST(Sip, DecodesTheReferenceSip)
{
  const Bytes packet = hex(SIP_HEX);
  SipData sip;
  std::string error;
  ASSERT_TRUE(decodeSip(viewOf(packet), &sip, &error)) << error;
  EXPECT_EQ(1000, sip.x);
  EXPECT_EQ(500, sip.y);
  EXPECT_EQ(1024, sip.theta);
  EXPECT_NEAR(M_PI / 2.0, sip.theta * 0.001534, 1e-3);
  EXPECT_EQ(200, sip.left_vel);
  EXPECT_EQ(200, sip.right_vel);
  EXPECT_TRUE(sip.motorsEnabled());
  EXPECT_TRUE(sip.sonarEnabled());
  EXPECT_FALSE(sip.estopPressed());
  ASSERT_EQ(2, sip.sonar_count);
  EXPECT_EQ(0, sip.sonar[0].transducer);
  EXPECT_EQ(500, sip.sonar[0].range);
  EXPECT_EQ(1, sip.sonar[1].transducer);
  EXPECT_EQ(4000, sip.sonar[1].range);
  EXPECT_EQ(0xFF, sip.digital_in);
  EXPECT_TRUE(sip.has_battery_x10);
  EXPECT_DOUBLE_EQ(12.5, sip.batteryVolts());
  EXPECT_TRUE(sip.has_fault_flags);
}

TEST(Sip, EncodeReproducesTheReferenceBytes)
{
  SipData sip;
  std::string error;
  ASSERT_TRUE(decodeSip(viewOf(hex(SIP_HEX)), &sip, &error));
  EXPECT_EQ(SIP_HEX, toHex(encodeSip(sip)));
}

TEST(Sip, OptionalTailFieldsAreAbsentWhenTheFirmwareStopsEarly)
{
  SipData sip = sipAt(1, 2, 3);
  sip.battery_decivolts = 121;
  const Bytes packet = encodeSip(sip);  // no tail
  SipData decoded;
  std::string error;
  ASSERT_TRUE(decodeSip(viewOf(packet), &decoded, &error)) << error;
  EXPECT_FALSE(decoded.has_battery_x10);
  EXPECT_FALSE(decoded.has_rot_vel);
  EXPECT_DOUBLE_EQ(12.1, decoded.batteryVolts());
}

TEST(Sip, RejectsShortAndInconsistentSips)
{
  Bytes packet = hex(SIP_HEX);
  SipData sip;
  std::string error;
  EXPECT_FALSE(decodeSip(PacketView{0x32, packet.data() + 4, 10}, &sip, &error));
  EXPECT_NE(std::string::npos, error.find("too short"));
  packet[4 + 18] = 30;  // sonar count 30, but the bytes are not there
  EXPECT_FALSE(decodeSip(viewOf(packet), &sip, &error));
  EXPECT_NE(std::string::npos, error.find("30 sonar readings"));
  EXPECT_FALSE(decodeSip(PacketView{0x20, packet.data() + 4, 37}, &sip, &error));
}

TEST(Sip, MasksPositionsToFifteenBits)
{
  SipData sip = sipAt(0xFFFF, 0x8001, 0);
  SipData decoded;
  std::string error;
  ASSERT_TRUE(decodeSip(viewOf(encodeSip(sip)), &decoded, &error));
  EXPECT_EQ(0x7FFF, decoded.x);
  EXPECT_EQ(0x0001, decoded.y);
}

TEST(Odometry, UnwrapsAcrossTheFifteenBitWrapBothWays)
{
  RobotParams params = robotParamsForSubtype("amigo-sh").value();  // 1 mm per unit
  OdometryIntegrator odom(params);
  odom.update(sipAt(32700, 32760, 0));
  EXPECT_DOUBLE_EQ(0.0, odom.pose().x);
  odom.update(sipAt(32767, 10, 0));  // x +67 mm; y wraps forward: 32760 -> 10 is +18 mm
  EXPECT_NEAR(0.067, odom.pose().x, 1e-9);
  EXPECT_NEAR(0.018, odom.pose().y, 1e-9);
  odom.update(sipAt(100, 32000, 0));  // x wraps forward (+101), y wraps back (10 -> 32000 is -778)
  EXPECT_NEAR(0.168, odom.pose().x, 1e-9);
  EXPECT_NEAR(-0.760, odom.pose().y, 1e-9);
  // A long drive: 50 m forward in 400 mm steps crosses the wrap once more; no drift.
  int x = 100;
  for (int i = 0; i < 125; ++i)
  {
    x = (x + 400) & 0x7FFF;
    odom.update(sipAt(static_cast<uint16_t>(x), 32000, 0));
  }
  EXPECT_NEAR(50.168, odom.pose().x, 1e-9);
}

TEST(Odometry, UsesTheAmigoDistanceFactorAndTheRobotHeading)
{
  RobotParams params = robotParamsForSubtype("amigo").value();  // 0.5083 mm per unit
  OdometryIntegrator odom(params);
  odom.update(sipAt(0, 0, 1024));  // robot counter heading 90 deg; the odometry frame starts at 0
  // The robot drives 1000 units along its own +y (its heading): odometry x forward.
  odom.update(sipAt(0, 1000, 1024));
  EXPECT_NEAR(0.5083, odom.pose().x, 1e-4);  // 0.001534 rad/unit is ARIA's rounding of 2 pi / 4096
  EXPECT_NEAR(0.0, odom.pose().y, 1e-4);
  EXPECT_NEAR(0.0, odom.pose().theta, 1e-9);
  odom.update(sipAt(0, 1000, 2048));  // turn left by 1024 units = 90 deg
  EXPECT_NEAR(M_PI / 2.0, odom.pose().theta, 2e-3);
  // The heading counter wraps at 4096: 4095 -> 1 is +2 units.
  odom.update(sipAt(0, 1000, 4095));
  const double before = odom.pose().theta;
  odom.update(sipAt(0, 1000, 1));
  EXPECT_NEAR(2 * 0.001534, normalizeAngle(odom.pose().theta - before), 1e-9);
}

TEST(Odometry, VelocitiesUseVelConvAndRotvel)
{
  OdometryIntegrator amigo(robotParamsForSubtype("amigo").value());
  SipData s = sipAt(0, 0, 0);
  s.left_vel = 100;
  s.right_vel = 300;
  amigo.update(s);
  EXPECT_NEAR(0.2 * 0.6154, amigo.linearVelocity(), 1e-9);
  EXPECT_NEAR(100 * 0.6154 * 0.011, amigo.angularVelocity(), 1e-9);
  s.has_battery_x10 = s.has_charge_state = s.has_rot_vel = true;
  s.rot_vel_x10 = 450;  // 45 deg/s
  amigo.update(s);
  EXPECT_NEAR(M_PI / 4.0, amigo.angularVelocity(), 1e-9);
}

TEST(Odometry, StaysContinuousAcrossARebase)
{
  OdometryIntegrator odom(robotParamsForSubtype("amigo-sh").value());
  odom.update(sipAt(0, 0, 0));
  odom.update(sipAt(1000, 0, 0));
  ASSERT_NEAR(1.0, odom.pose().x, 1e-9);
  odom.rebase();  // reconnection: the robot's counters may have been reset
  odom.update(sipAt(5000, 5000, 2048));
  EXPECT_NEAR(1.0, odom.pose().x, 1e-9);
  EXPECT_NEAR(0.0, odom.pose().y, 1e-9);
  // Driving forward along the robot's counter heading (180 deg) continues along odometry +x.
  odom.update(sipAt(4500, 5000, 2048));
  EXPECT_NEAR(1.5, odom.pose().x, 1e-4);  // 2048 x 0.001534 is pi + 4e-5
  EXPECT_NEAR(0.0, odom.pose().y, 1e-4);
}

TEST(Subtype, SelectsTheConversionFactorsFromSync2)
{
  std::string error;
  std::string warning;
  auto amigo = selectRobotParams("AMIGO", "", &error, &warning);
  ASSERT_TRUE(amigo.has_value());
  EXPECT_DOUBLE_EQ(0.5083, amigo->dist_conv_mm);
  EXPECT_DOUBLE_EQ(0.6154, amigo->vel_conv_mm_s);
  EXPECT_NEAR(0.076, amigo->sonar[0].x_m, 1e-12);
  auto sh = selectRobotParams("amigo-sh", "", &error, &warning);
  ASSERT_TRUE(sh.has_value());
  EXPECT_DOUBLE_EQ(1.0, sh->dist_conv_mm);
  EXPECT_DOUBLE_EQ(1.0, sh->vel_conv_mm_s);
  EXPECT_NEAR(0.144, sh->sonar[2].x_m, 1e-12);
  EXPECT_NEAR(-145.0 * M_PI / 180.0, sh->sonar[6].heading_rad, 1e-12);
  EXPECT_TRUE(selectRobotParams("amigo-sh-tim5xx", "", &error, &warning).has_value());
  EXPECT_TRUE(warning.empty());
}

TEST(Subtype, RefusesAnUnknownSubtypeUnlessOverridden)
{
  std::string error;
  std::string warning;
  EXPECT_FALSE(selectRobotParams("p3dx", "", &error, &warning).has_value());
  EXPECT_NE(std::string::npos, error.find("'p3dx'"));
  EXPECT_NE(std::string::npos, error.find("subtype"));
  error.clear();
  auto forced = selectRobotParams("box", "amigo", &error, &warning);
  ASSERT_TRUE(forced.has_value());
  EXPECT_EQ("amigo", forced->subtype);
  EXPECT_NE(std::string::npos, warning.find("'box'"));
  EXPECT_FALSE(selectRobotParams("amigo", "p2dx", &error, &warning).has_value());
  EXPECT_NE(std::string::npos, error.find("p2dx"));
}

TEST(Config, RoundTripsAllFieldsAndToleratesShortPackets)
{
  ConfigData c;
  c.robot_type = "Pioneer";
  c.subtype = "amigo-sh";
  c.serial_number = "SN1";
  c.name = "bot";
  c.sip_cycle_ms = 100;
  c.watchdog_ms = 2000;
  c.trans_vel_max = 750;
  c.drift_factor = -12;
  c.firmware_version = "1.2";
  c.charge_threshold = 77;
  const Bytes packet = encodeConfig(c);
  ConfigData d;
  std::string error;
  ASSERT_TRUE(decodeConfig(viewOf(packet), &d, &error)) << error;
  EXPECT_EQ(57, d.fields_present);
  EXPECT_EQ("amigo-sh", d.subtype);
  EXPECT_EQ("bot", d.name);
  EXPECT_EQ(100, d.sip_cycle_ms);
  EXPECT_EQ(2000, d.watchdog_ms);
  EXPECT_EQ(750, d.trans_vel_max);
  EXPECT_EQ(-12, d.drift_factor);
  EXPECT_EQ("1.2", d.firmware_version);
  EXPECT_EQ(77, d.charge_threshold);
  // Old firmware stopping after the name: the rest stays zero.
  PacketView shorter = viewOf(packet);
  shorter.size = 8 + 9 + 4 + 1 + 10 + 4;  // three strings, u8, five u16, "bot"
  ASSERT_TRUE(decodeConfig(shorter, &d, &error)) << error;
  EXPECT_EQ(10, d.fields_present);
  EXPECT_EQ(0, d.watchdog_ms);
  PacketView garbage{PACKET_CONFIG, packet.data() + 4, 5};
  EXPECT_FALSE(decodeConfig(garbage, &d, &error));
}

TEST(Sync2, DecodesTheThreeStringsAndRejectsMissingOnes)
{
  const Bytes reply = encodeSync2(RobotIdentity{"AMRISim", "Pioneer", "amigo-sh"});
  RobotIdentity id;
  std::string error;
  ASSERT_TRUE(decodeSync2(viewOf(reply), &id, &error));
  EXPECT_EQ("AMRISim", id.name);
  EXPECT_EQ("Pioneer", id.robot_class);
  EXPECT_EQ("amigo-sh", id.subtype);
  PacketView truncated = viewOf(reply);
  truncated.size -= 2;  // last string lacks its NUL
  EXPECT_FALSE(decodeSync2(truncated, &id, &error));
}

}  // namespace amigobot_driver
