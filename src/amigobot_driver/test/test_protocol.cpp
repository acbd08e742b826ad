// Golden bytes: the framing and command examples of docs/amigobot_protocol.md ("Packet framing", "Commands used").
#include <gtest/gtest.h>

#include "amigobot_driver/protocol.h"
#include "amigobot_driver/sip.h"
#include "test_helpers.h"

namespace amigobot_driver
{
using namespace protocol;
using test::hex;
using test::toHex;

#define EXPECT_BYTES(expected_hex, actual) EXPECT_EQ(expected_hex, toHex(actual))

TEST(Codec, BareCommandsMatchTheReference)
{
  EXPECT_BYTES("FA FB 03 00 00 00", encodeBare(SYNC0));
  EXPECT_BYTES("FA FB 03 00 00 00", encodeBare(PULSE));
  EXPECT_BYTES("FA FB 03 01 00 01", encodeBare(SYNC1));
  EXPECT_BYTES("FA FB 03 02 00 02", encodeBare(SYNC2));
  EXPECT_BYTES("FA FB 03 07 00 07", encodeBare(SETO));
  EXPECT_BYTES("FA FB 03 1D 00 1D", encodeBare(STOP));
}

TEST(Codec, IntegerCommandsMatchTheReference)
{
  EXPECT_BYTES("FA FB 06 01 3B 01 00 02 3B", encodeInt(OPEN, 1));
  EXPECT_BYTES("FA FB 06 02 3B 01 00 03 3B", encodeInt(CLOSE, 1));
  EXPECT_BYTES("FA FB 06 04 3B 01 00 05 3B", encodeInt(ENABLE, 1));
  EXPECT_BYTES("FA FB 06 04 3B 00 00 04 3B", encodeInt(ENABLE, 0));
  EXPECT_BYTES("FA FB 06 1C 3B 01 00 1D 3B", encodeInt(SONAR, 1));
  EXPECT_BYTES("FA FB 06 0B 3B C8 00 D3 3B", encodeInt(VEL, 200));
  EXPECT_BYTES("FA FB 06 0B 1B C8 00 D3 1B", encodeInt(VEL, -200));
  EXPECT_BYTES("FA FB 06 15 3B 1E 00 33 3B", encodeInt(RVEL, 30));
  EXPECT_BYTES("FA FB 06 15 1B 1E 00 33 1B", encodeInt(RVEL, -30));
  EXPECT_BYTES("FA FB 06 05 3B 2C 01 31 3C", encodeInt(SETA, 300));
  EXPECT_BYTES("FA FB 06 05 1B 2C 01 31 1C", encodeInt(SETA, -300));
  EXPECT_BYTES("FA FB 06 12 3B 01 00 13 3B", encodeInt(CONFIG, 1));
  EXPECT_BYTES("FA FB 06 13 3B 02 00 15 3B", encodeInt(ENCODER, 2));
  EXPECT_BYTES("FA FB 06 32 3B 02 00 34 3B", encodeInt(HOSTBAUD, 2));
}

TEST(Codec, Vel2PacksRightInTheLowByteAriaStyle)
{
  EXPECT_BYTES("FA FB 06 20 3B 05 0A 25 45", encodeVel2(200.0, 100.0, 20));
  // Left -200 mm/s (-10 units), right +100 (+5): the word 0xF605 is negative, so ARIA sends 0x1B + 2555.
  EXPECT_BYTES("FA FB 06 20 1B FB 09 1B 24", encodeVel2(-200.0, 100.0, 20));
  // Wheel speeds beyond +-127 units are clamped, never wrapped (ARIA's +128 -> -128 bug).
  const Bytes clamped = encodeVel2(5000.0, -5000.0, 20);
  const PacketView view{clamped[3], clamped.data() + 4, clamped.size() - 6};
  const int word = decodeIntArg(view).value() & 0xFFFF;
  EXPECT_EQ(-127, static_cast<int8_t>(word & 0xFF));
  EXPECT_EQ(127, static_cast<int8_t>(word >> 8));
}

TEST(Codec, Vel2PlayerAndAriaStylesDecodeToTheSameWord)
{
  const Bytes player = hex("FA FB 06 20 3B 05 F6 26 31");
  const Bytes aria = hex("FA FB 06 20 1B FB 09 1B 24");
  EXPECT_EQ(checksum(player.data() + 3, 4), 0x2631);
  const PacketView pv{player[3], player.data() + 4, 3};
  const PacketView av{aria[3], aria.data() + 4, 3};
  EXPECT_EQ(0xF605, decodeIntArg(pv).value() & 0xFFFF);
  EXPECT_EQ(0xF605, decodeIntArg(av).value() & 0xFFFF);
}

TEST(Codec, StringCommandMatchesTheReference)
{
  EXPECT_BYTES("FA FB 07 0F 2B 02 68 69 11 FA", encodeString(SAY, "hi", false));
  const Bytes with_nul = encodeString(SAY, "hi", true);
  EXPECT_EQ(0x00, with_nul[with_nul.size() - 3]);
  EXPECT_EQ(0x02, with_nul[5]);  // the length byte does not count the NUL
  const PacketView view{with_nul[3], with_nul.data() + 4, with_nul.size() - 6};
  EXPECT_EQ("hi", decodeStringArg(view).value());
}

TEST(Codec, Sync2ReplyOfAmrisimMatchesTheReference)
{
  const Bytes reply = encodeSync2(RobotIdentity{"AMRISim", "Pioneer", "amigo-sh"});
  EXPECT_EQ(0x1C, reply[2]);
  EXPECT_EQ(0xAA, reply[reply.size() - 2]);
  EXPECT_EQ(0x95, reply[reply.size() - 1]);
}

TEST(Codec, ChecksumOddLengthXorsTheLastByte)
{
  const uint8_t data[] = {0x0F, 0x2B, 0x02, 0x68, 0x69};
  EXPECT_EQ(0x11FA, checksum(data, sizeof(data)));
  const uint8_t one[] = {0x1D};
  EXPECT_EQ(0x001D, checksum(one, 1));
}

TEST(Codec, RefusesOutOfRangeArgumentsAndOversizedPackets)
{
  EXPECT_THROW(encodeInt(VEL, 70000), std::out_of_range);
  EXPECT_THROW(encodeInt(VEL, -32768), std::out_of_range);
  EXPECT_NO_THROW(encodeInt(VEL, -32767));
  EXPECT_THROW(encodeString(SAY, std::string(200, 'a'), false), std::length_error);
  EXPECT_THROW(buildPacket(SAY, Bytes(195, 0)), std::length_error);
}

TEST(Codec, HostBaudCodes)
{
  EXPECT_EQ(2, hostBaudCode(38400).value());
  EXPECT_EQ(4, hostBaudCode(115200).value());
  EXPECT_FALSE(hostBaudCode(4800).has_value());
  EXPECT_EQ(57600, baudForHostBaudCode(3));
  EXPECT_EQ(0, baudForHostBaudCode(7));
}

TEST(Codec, DecodeIntArgRejectsMalformedPayloads)
{
  const uint8_t no_type[] = {0xC8, 0x00, 0x00};
  EXPECT_FALSE(decodeIntArg(PacketView{VEL, no_type, 3}).has_value());
  const uint8_t short_int[] = {ARG_INT, 0x01};
  EXPECT_FALSE(decodeIntArg(PacketView{VEL, short_int, 2}).has_value());
  const uint8_t bad_string[] = {ARG_STR, 9, 'a'};
  EXPECT_FALSE(decodeStringArg(PacketView{SAY, bad_string, 3}).has_value());
}

}  // namespace amigobot_driver
