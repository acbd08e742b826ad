// PacketParser against good, corrupt, truncated, garbage-prefixed and back-to-back packets.
#include <gtest/gtest.h>

#include "amigobot_driver/packet_parser.h"
#include "amigobot_driver/sip.h"
#include "test_helpers.h"

namespace amigobot_driver
{
using namespace protocol;
using test::cat;
using test::hex;
using test::parseAll;

namespace
{
const Bytes SIP =
    hex("FA FB 28 32 E8 03 F4 01 00 04 C8 00 C8 00 7D 00 00 00 00 03 00 00 02 00 F4 01 01 A0 0F 00 00 00 FF FF 7D 00 "
        "00 00 00 00 00 E3 6B");
const Bytes SYNC2_REPLY = encodeSync2(RobotIdentity{"AMRISim", "Pioneer", "amigo-sh"});
}  // namespace

TEST(PacketParser, DeliversAGoodPacket)
{
  PacketParser parser;
  const auto packets = parseAll(&parser, SIP);
  ASSERT_EQ(1u, packets.size());
  EXPECT_EQ(0x32, packets[0].type);
  EXPECT_EQ(37u, packets[0].payload.size());
  EXPECT_EQ(0u, parser.stats().errors());
  EXPECT_EQ(0u, parser.stats().garbage_bytes);
  EXPECT_EQ(0u, parser.bufferedBytes());
}

TEST(PacketParser, BackToBackPacketsInAnyChunkingComeOutInOrder)
{
  const Bytes stream = cat({SIP, encodeBare(SYNC0), SYNC2_REPLY, SIP, encodeInt(VEL, -200)});
  for (size_t chunk : {1u, 2u, 3u, 7u, 64u, 1000u})
  {
    PacketParser parser;
    const auto packets = parseAll(&parser, stream, chunk);
    ASSERT_EQ(5u, packets.size()) << "chunk " << chunk;
    EXPECT_EQ(0x32, packets[0].type);
    EXPECT_EQ(0x00, packets[1].type);
    EXPECT_EQ(0x02, packets[2].type);
    EXPECT_EQ(0x32, packets[3].type);
    EXPECT_EQ(VEL, packets[4].type);
    EXPECT_EQ(0u, parser.stats().errors()) << "chunk " << chunk;
  }
}

TEST(PacketParser, SkipsGarbageBeforeAPacketIncludingFalseHeaders)
{
  // "WMS2\r" (ARIA's radio-modem wake-up), a lone FA, an FA FA, then the packet (FA FA FA FB ...).
  const Bytes stream = cat({hex("57 4D 53 32 0D FA 00 FA FA"), SIP});
  PacketParser parser;
  const auto packets = parseAll(&parser, stream, 3);
  ASSERT_EQ(1u, packets.size());
  EXPECT_EQ(0x32, packets[0].type);
  EXPECT_EQ(9u, parser.stats().garbage_bytes);
}

TEST(PacketParser, DropsABadChecksumAndRecoversOnTheNextPacket)
{
  Bytes corrupt = SIP;
  corrupt[10] ^= 0x40;  // a payload bit flipped on the line
  PacketParser parser;
  const auto packets = parseAll(&parser, cat({corrupt, SYNC2_REPLY, SIP}), 5);
  ASSERT_EQ(2u, packets.size());
  EXPECT_EQ(0x02, packets[0].type);
  EXPECT_EQ(0x32, packets[1].type);
  EXPECT_EQ(1u, parser.stats().bad_checksums);
  EXPECT_EQ(0u, parser.stats().truncated);
}

TEST(PacketParser, DropsATruncatedPacketFollowedByAGoodOne)
{
  const Bytes truncated(SIP.begin(), SIP.begin() + 20);
  PacketParser parser;
  const auto packets = parseAll(&parser, cat({truncated, SIP, encodeBare(SYNC1)}), 4);
  ASSERT_EQ(2u, packets.size());
  EXPECT_EQ(0x32, packets[0].type);
  EXPECT_EQ(0x01, packets[1].type);
  EXPECT_EQ(1u, parser.stats().truncated);
}

TEST(PacketParser, AbandonsAPartialPacketAfterTheGapTimeout)
{
  PacketParser parser(0.1);
  const Bytes partial(SIP.begin(), SIP.begin() + 30);
  int delivered = 0;
  auto handler = [&delivered](const PacketView&) { ++delivered; };
  parser.feed(partial.data(), partial.size(), 10.0, handler);
  parser.checkTimeout(10.05, handler);
  EXPECT_EQ(30u, parser.bufferedBytes());  // still within the gap
  parser.checkTimeout(10.2, handler);
  EXPECT_EQ(0u, parser.bufferedBytes());
  EXPECT_EQ(1u, parser.stats().truncated);
  parser.feed(SIP.data(), SIP.size(), 10.3, handler);
  EXPECT_EQ(1, delivered);
}

TEST(PacketParser, RejectsImpossibleCountBytes)
{
  PacketParser parser;
  const auto packets = parseAll(&parser, cat({hex("FA FB 02 00 00"), hex("FA FB 00"), encodeBare(SYNC0)}));
  ASSERT_EQ(1u, packets.size());
  EXPECT_EQ(2u, parser.stats().bad_counts);
}

TEST(PacketParser, FindsAPacketHiddenInsideARejectedSpan)
{
  // A false header whose count swallows a real packet: the parser must rescan inside the rejected bytes.
  const Bytes stream = cat({hex("FA FB 10 11 22"), encodeInt(ENABLE, 1), hex("00 00 00 00 00 00")});
  PacketParser parser;
  const auto packets = parseAll(&parser, stream);
  ASSERT_EQ(1u, packets.size());
  EXPECT_EQ(ENABLE, packets[0].type);
}

TEST(PacketParser, SurvivesEveryKthPacketCorrupted)
{
  Bytes stream;
  for (int i = 0; i < 100; ++i)
  {
    Bytes p = SIP;
    if (i % 7 == 3)
    {
      p[p.size() - 1] ^= 0x01;
    }
    stream.insert(stream.end(), p.begin(), p.end());
  }
  PacketParser parser;
  const auto packets = parseAll(&parser, stream, 13);
  EXPECT_EQ(86u, packets.size());  // 100 minus 14 corrupted (i = 3, 10, ..., 94)
  EXPECT_EQ(14u, parser.stats().bad_checksums);
}

}  // namespace amigobot_driver
