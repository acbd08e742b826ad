#include "amigobot_driver/protocol.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amigobot_driver
{
namespace protocol
{
std::string commandName(uint8_t command)
{
  switch (command)
  {
    case PULSE:
      return "PULSE/SYNC0";
    case OPEN:
      return "OPEN/SYNC1";
    case CLOSE:
      return "CLOSE/SYNC2";
    case POLLING:
      return "POLLING";
    case ENABLE:
      return "ENABLE";
    case SETA:
      return "SETA";
    case SETV:
      return "SETV";
    case SETO:
      return "SETO";
    case MOVE:
      return "MOVE";
    case ROTATE:
      return "ROTATE";
    case SETRV:
      return "SETRV";
    case VEL:
      return "VEL";
    case HEAD:
      return "HEAD";
    case DHEAD:
      return "DHEAD";
    case SAY:
      return "SAY";
    case JOYINFO:
      return "JOYINFO";
    case CONFIG:
      return "CONFIG";
    case ENCODER:
      return "ENCODER";
    case RVEL:
      return "RVEL";
    case SETRA:
      return "SETRA";
    case SONAR:
      return "SONAR";
    case STOP:
      return "STOP";
    case DIGOUT:
      return "DIGOUT";
    case VEL2:
      return "VEL2";
    case ADSEL:
      return "ADSEL";
    case IOREQUEST:
      return "IOREQUEST";
    case TTY2:
      return "TTY2";
    case GETAUX:
      return "GETAUX";
    case BUMPSTALL:
      return "BUMPSTALL";
    case HOSTBAUD:
      return "HOSTBAUD";
    case AUX1BAUD:
      return "AUX1BAUD";
    case AUX2BAUD:
      return "AUX2BAUD";
    case AUX3BAUD:
      return "AUX3BAUD";
    case ESTOP:
      return "ESTOP";
    case TTY3:
      return "TTY3";
    case GETAUX2:
      return "GETAUX2";
    case ROTKP:
      return "ROTKP";
    case ROTKV:
      return "ROTKV";
    case ROTKI:
      return "ROTKI";
    case TRANSKP:
      return "TRANSKP";
    case TRANSKV:
      return "TRANSKV";
    case TRANSKI:
      return "TRANSKI";
    case REVCOUNT:
      return "REVCOUNT";
    case DRIFTFACTOR:
      return "DRIFTFACTOR";
    case SOUND:
      return "SOUND";
    case PLAYLIST:
      return "PLAYLIST";
    case SOUNDTOG:
      return "SOUNDTOG";
    case TICKSMM:
      return "TICKSMM";
    default:
      return "?" + std::to_string(command);
  }
}

namespace
{
constexpr int BAUD_BY_CODE[] = {9600, 19200, 38400, 57600, 115200};
}

std::optional<int> hostBaudCode(int baud)
{
  for (int code = 0; code < 5; ++code)
  {
    if (BAUD_BY_CODE[code] == baud)
    {
      return code;
    }
  }
  return std::nullopt;
}

int baudForHostBaudCode(int code)
{
  return (code >= 0 && code < 5) ? BAUD_BY_CODE[code] : 0;
}

uint16_t checksum(const uint8_t* data, size_t size)
{
  uint16_t sum = 0;
  size_t i = 0;
  for (; i + 1 < size; i += 2)
  {
    sum = static_cast<uint16_t>(sum + ((data[i] << 8) | data[i + 1]));
  }
  if (i < size)
  {
    sum ^= data[i];
  }
  return sum;
}

Bytes buildPacket(uint8_t command_or_type, const uint8_t* payload, size_t payload_size)
{
  const size_t total = FRAME_HEADER_BYTES + 1 + payload_size + CHECKSUM_BYTES;
  if (total > MAX_BUILT_PACKET_BYTES)
  {
    throw std::length_error("AmigoBot packet of " + std::to_string(total) + " bytes exceeds the " +
                            std::to_string(MAX_BUILT_PACKET_BYTES) + "-byte limit");
  }
  Bytes packet;
  packet.reserve(total);
  packet.push_back(HEADER1);
  packet.push_back(HEADER2);
  packet.push_back(static_cast<uint8_t>(1 + payload_size + CHECKSUM_BYTES));
  packet.push_back(command_or_type);
  packet.insert(packet.end(), payload, payload + payload_size);
  const uint16_t sum = checksum(packet.data() + FRAME_HEADER_BYTES, 1 + payload_size);
  packet.push_back(static_cast<uint8_t>(sum >> 8));
  packet.push_back(static_cast<uint8_t>(sum & 0xFF));
  return packet;
}

Bytes encodeBare(uint8_t command)
{
  return buildPacket(command, nullptr, 0);
}

Bytes encodeInt(uint8_t command, int value)
{
  if (value < -32767 || value > 65535)
  {
    throw std::out_of_range("integer argument " + std::to_string(value) + " of " + commandName(command) +
                            " is outside [-32767, 65535]");
  }
  const unsigned magnitude = static_cast<unsigned>(value < 0 ? -value : value);
  const uint8_t payload[3] = {value < 0 ? ARG_NINT : ARG_INT, static_cast<uint8_t>(magnitude & 0xFF),
                              static_cast<uint8_t>(magnitude >> 8)};
  return buildPacket(command, payload, sizeof(payload));
}

Bytes encodeString(uint8_t command, const std::string& text, bool append_nul)
{
  if (text.size() > 199)
  {
    throw std::length_error("string argument of " + commandName(command) + " is longer than 199 characters");
  }
  Bytes payload;
  payload.push_back(ARG_STR);
  payload.push_back(static_cast<uint8_t>(text.size()));
  payload.insert(payload.end(), text.begin(), text.end());
  if (append_nul)
  {
    payload.push_back(0);
  }
  return buildPacket(command, payload);
}

Bytes encodeVel2(double left_mm_s, double right_mm_s, int divisor)
{
  if (divisor <= 0)
  {
    throw std::invalid_argument("VEL2 divisor must be positive");
  }
  auto units = [divisor](double mm_s) {
    const double u = std::round(mm_s / divisor);
    // +-127, not 128: ARIA's +128 wraps to -128 when cast to a signed char.
    return static_cast<int>(std::clamp(std::isfinite(u) ? u : 0.0, -127.0, 127.0));
  };
  const int left = units(left_mm_s);
  const int right = units(right_mm_s);
  const auto word = static_cast<int16_t>(static_cast<uint16_t>(((left & 0xFF) << 8) | (right & 0xFF)));
  return encodeInt(VEL2, word);
}

std::optional<int> decodeIntArg(const PacketView& packet)
{
  if (packet.size < 3 || (packet.payload[0] != ARG_INT && packet.payload[0] != ARG_NINT))
  {
    return std::nullopt;
  }
  const int magnitude = readU16(packet.payload + 1);
  return packet.payload[0] == ARG_INT ? magnitude : -magnitude;
}

std::optional<std::string> decodeStringArg(const PacketView& packet)
{
  if (packet.size < 2 || packet.payload[0] != ARG_STR || packet.size < 2u + packet.payload[1])
  {
    return std::nullopt;
  }
  return std::string(reinterpret_cast<const char*>(packet.payload + 2), packet.payload[1]);
}

}  // namespace protocol
}  // namespace amigobot_driver
