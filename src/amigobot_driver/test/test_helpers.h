// Small helpers shared by the gtests.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "amigobot_driver/packet_parser.h"
#include "amigobot_driver/protocol.h"

namespace amigobot_driver
{
namespace test
{
// "FA FB 03 00 00 00" -> bytes.
inline Bytes hex(const std::string& text)
{
  Bytes out;
  std::istringstream in(text);
  std::string token;
  while (in >> token)
  {
    out.push_back(static_cast<uint8_t>(std::stoul(token, nullptr, 16)));
  }
  return out;
}

inline std::string toHex(const Bytes& bytes)
{
  std::string out;
  char buf[4];
  for (size_t i = 0; i < bytes.size(); ++i)
  {
    std::snprintf(buf, sizeof(buf), "%02X", bytes[i]);
    out += (i ? " " : "") + std::string(buf);
  }
  return out;
}

inline Bytes cat(const std::vector<Bytes>& parts)
{
  Bytes out;
  for (const auto& p : parts)
  {
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

struct Collected
{
  uint8_t type;
  Bytes payload;
};

// Feeds bytes into a parser (in chunks of chunk_size) and returns every packet it delivers.
inline std::vector<Collected> parseAll(PacketParser* parser, const Bytes& bytes, size_t chunk_size = 1000000,
                                       double now = 0.0)
{
  std::vector<Collected> out;
  auto handler = [&out](const protocol::PacketView& p) {
    out.push_back(Collected{p.type, Bytes(p.payload, p.payload + p.size)});
  };
  for (size_t i = 0; i < bytes.size(); i += chunk_size)
  {
    const size_t n = std::min(chunk_size, bytes.size() - i);
    parser->feed(bytes.data() + i, n, now, handler);
  }
  return out;
}
}  // namespace test
}  // namespace amigobot_driver
