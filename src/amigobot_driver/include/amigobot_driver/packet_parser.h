// Stream parser for AmigoBot packets: finds FA FB frames in a byte stream, verifies checksums, resynchronises
// after garbage, truncated packets and bad checksums (drops them, counts them, goes on).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "amigobot_driver/protocol.h"

namespace amigobot_driver
{
struct ParserStats
{
  uint64_t packets = 0;        // valid packets delivered
  uint64_t bad_checksums = 0;  // complete frames whose checksum did not match
  uint64_t truncated = 0;      // frames cut short (a new header inside, or an inter-byte gap timeout)
  uint64_t bad_counts = 0;     // headers followed by an impossible count byte (< 3)
  uint64_t garbage_bytes = 0;  // bytes skipped while looking for a header
  uint64_t bytes = 0;          // all bytes fed
  uint64_t errors() const { return bad_checksums + truncated + bad_counts; }
};

class PacketParser
{
public:
  using Handler = std::function<void(const protocol::PacketView&)>;

  // gap_timeout_s: a partial packet with no new byte for this long is abandoned (ARIA: 100 ms).
  explicit PacketParser(double gap_timeout_s = 0.1);

  // Feeds bytes received at monotonic time now_s [s]; calls on_packet for every valid packet, in order.
  void feed(const uint8_t* data, size_t size, double now_s, const Handler& on_packet);
  // Abandons a partial packet that has seen no byte for gap_timeout_s; call when a read times out.
  void checkTimeout(double now_s, const Handler& on_packet);
  // Forgets buffered bytes (e.g. after a baud change or reconnection); stats are kept.
  void reset();

  const ParserStats& stats() const { return stats_; }
  size_t bufferedBytes() const { return buffer_.size() - start_; }

private:
  void process(const Handler& on_packet, bool flush_partial);

  double gap_timeout_s_;
  double last_byte_time_s_ = 0.0;
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;  // first unconsumed byte in buffer_
  ParserStats stats_;
};

}  // namespace amigobot_driver
