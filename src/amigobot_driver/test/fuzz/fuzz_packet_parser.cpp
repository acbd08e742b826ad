// libFuzzer target for the packet parser and the robot-packet decoders (docs in test/fuzz/README.md).
// The first input byte chooses the chunk size, so framing is exercised across every read boundary.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "amigobot_driver/packet_parser.h"
#include "amigobot_driver/protocol.h"
#include "amigobot_driver/sip.h"

using namespace amigobot_driver;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  if (size == 0)
  {
    return 0;
  }
  const size_t chunk = 1 + data[0] % 64;
  PacketParser parser(0.1);
  uint64_t delivered = 0;
  auto handler = [&delivered](const protocol::PacketView& p) {
    ++delivered;
    // Every delivered packet must re-encode to a frame of the same size. Only frames within the limit for
    // packets we build are re-encoded: a robot may send up to 258 bytes, more than a client may (200).
    if (protocol::FRAME_HEADER_BYTES + 1 + p.size + protocol::CHECKSUM_BYTES <= protocol::MAX_BUILT_PACKET_BYTES)
    {
      const Bytes rebuilt = protocol::buildPacket(p.type, p.payload, p.size);
      if (rebuilt.size() != p.size + 6)
      {
        std::abort();
      }
    }
    std::string error;
    SipData sip;
    ConfigData config;
    RobotIdentity identity;
    if (protocol::isStandardSip(p.type) && decodeSip(p, &sip, &error))
    {
      if (sip.sonar_count > MAX_SONAR_READINGS_PER_SIP || sip.x > 0x7FFF)
      {
        std::abort();
      }
      OdometryIntegrator odom(robotParamsForSubtype("amigo").value());
      odom.update(sip);
      odom.update(sip);
    }
    decodeConfig(p, &config, &error);
    decodeSync2(p, &identity, &error);
    protocol::decodeIntArg(p);
    protocol::decodeStringArg(p);
  };
  double now = 0.0;
  for (size_t i = 1; i < size; i += chunk)
  {
    const size_t n = std::min(chunk, size - i);
    parser.feed(data + i, n, now, handler);
    // Never more than one maximal packet plus one read is held back.
    if (parser.bufferedBytes() > protocol::MAX_PACKET_BYTES + chunk)
    {
      std::abort();
    }
    now += (data[i] & 0x80) ? 0.2 : 0.01;  // sometimes a gap longer than the 100 ms timeout
    parser.checkTimeout(now, handler);
  }
  if (delivered != parser.stats().packets)
  {
    std::abort();
  }
  return 0;
}
