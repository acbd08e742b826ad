#include "amigobot_driver/packet_parser.h"

#include <algorithm>

namespace amigobot_driver
{
using protocol::CHECKSUM_BYTES;
using protocol::FRAME_HEADER_BYTES;
using protocol::HEADER1;
using protocol::HEADER2;

PacketParser::PacketParser(double gap_timeout_s) : gap_timeout_s_(gap_timeout_s)
{
  buffer_.reserve(4 * protocol::MAX_PACKET_BYTES);
}

void PacketParser::reset()
{
  buffer_.clear();
  start_ = 0;
}

void PacketParser::feed(const uint8_t* data, size_t size, double now_s, const Handler& on_packet)
{
  if (size == 0)
  {
    return;
  }
  // Compact before growing so the buffer stays bounded by one packet plus one read.
  if (start_ > 0 && start_ * 2 >= buffer_.size())
  {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
  stats_.bytes += size;
  last_byte_time_s_ = now_s;
  process(on_packet, false);
}

void PacketParser::checkTimeout(double now_s, const Handler& on_packet)
{
  if (bufferedBytes() > 0 && now_s - last_byte_time_s_ > gap_timeout_s_)
  {
    process(on_packet, true);
  }
}

void PacketParser::process(const Handler& on_packet, bool flush_partial)
{
  while (start_ < buffer_.size())
  {
    const uint8_t* p = buffer_.data() + start_;
    const size_t available = buffer_.size() - start_;
    // 1. Header: skip everything that cannot start FA FB.
    if (p[0] != HEADER1)
    {
      const auto* next = static_cast<const uint8_t*>(std::find(p, p + available, HEADER1));
      const size_t skipped = static_cast<size_t>(next - p);
      stats_.garbage_bytes += skipped;
      start_ += skipped;
      continue;
    }
    if (available < 2)
    {
      if (flush_partial)
      {
        ++stats_.garbage_bytes;
        ++start_;
      }
      return;
    }
    if (p[1] != HEADER2)
    {
      ++stats_.garbage_bytes;
      ++start_;
      continue;
    }
    if (available < FRAME_HEADER_BYTES)
    {
      if (flush_partial)
      {
        ++stats_.truncated;
        start_ += 1;  // rescan after this header byte
        continue;
      }
      return;
    }
    const size_t count = p[2];
    if (count < protocol::MIN_COUNT)
    {
      ++stats_.bad_counts;
      start_ += 1;
      continue;
    }
    const size_t total = FRAME_HEADER_BYTES + count;
    if (available < total)
    {
      if (flush_partial)
      {
        ++stats_.truncated;
        start_ += 1;
        continue;
      }
      return;
    }
    const uint8_t* body = p + FRAME_HEADER_BYTES;
    const size_t body_size = count - CHECKSUM_BYTES;
    const uint16_t expected = static_cast<uint16_t>((body[body_size] << 8) | body[body_size + 1]);
    if (protocol::checksum(body, body_size) != expected)
    {
      // Either noise or a packet cut short and followed by the next one. In both cases rescan from the byte
      // after this header: a real packet may start inside the rejected span.
      const uint8_t* inner = p + 2;
      bool has_inner_header = false;
      for (; inner + 1 < p + total; ++inner)
      {
        if (inner[0] == HEADER1 && inner[1] == HEADER2)
        {
          has_inner_header = true;
          break;
        }
      }
      ++(has_inner_header ? stats_.truncated : stats_.bad_checksums);
      start_ += 1;
      continue;
    }
    protocol::PacketView view;
    view.type = body[0];
    view.payload = body + 1;
    view.size = body_size - 1;
    ++stats_.packets;
    start_ += total;
    on_packet(view);
  }
  buffer_.clear();
  start_ = 0;
}

}  // namespace amigobot_driver
