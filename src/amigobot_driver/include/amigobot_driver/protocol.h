// AmigoBot / ARIA (P2OS, AmigOS, AmigoSH) packet codec: framing, checksum, argument types, command numbers.
// Reference: docs/amigobot_protocol.md ("Packet framing", "Commands used"). No ROS, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace amigobot_driver
{
using Bytes = std::vector<uint8_t>;

namespace protocol
{
constexpr uint8_t HEADER1 = 0xFA;
constexpr uint8_t HEADER2 = 0xFB;
// FA FB count: the count byte is the number of bytes after it, including the two checksum bytes.
constexpr size_t FRAME_HEADER_BYTES = 3;
constexpr size_t CHECKSUM_BYTES = 2;
constexpr size_t MIN_COUNT = 3;  // type/command byte + checksum
constexpr size_t MAX_PACKET_BYTES = 255 + FRAME_HEADER_BYTES;
// Spec limit quoted by ARIA: 200 bytes per packet; we refuse to build larger ones.
constexpr size_t MAX_BUILT_PACKET_BYTES = 200;

// Argument type bytes (client -> robot).
constexpr uint8_t ARG_INT = 0x3B;   // non-negative integer, 2 bytes LSB first
constexpr uint8_t ARG_NINT = 0x1B;  // negative integer, absolute value, 2 bytes LSB first
constexpr uint8_t ARG_STR = 0x2B;   // length byte + characters

// Robot -> client packet types.
constexpr uint8_t PACKET_SYNC0 = 0x00;
constexpr uint8_t PACKET_SYNC1 = 0x01;
constexpr uint8_t PACKET_SYNC2 = 0x02;
constexpr uint8_t PACKET_CONFIG = 0x20;
constexpr uint8_t PACKET_SIP_STOPPED = 0x32;
constexpr uint8_t PACKET_SIP_MOVING = 0x33;
constexpr uint8_t PACKET_ENCODER = 0x90;
inline bool isStandardSip(uint8_t type)
{
  // ARIA accepts 0x32/0x33; p2os 0x30-0x34 (older firmware). Accept the wider range.
  return type >= 0x30 && type <= 0x34;
}

// Client -> robot command numbers an AmigoBot (AmigOS / AmigoSH firmware) understands (ARIA ArCommands.h).
enum Command : uint8_t
{
  PULSE = 0,
  SYNC0 = 0,
  OPEN = 1,
  SYNC1 = 1,
  CLOSE = 2,
  SYNC2 = 2,
  POLLING = 3,
  ENABLE = 4,
  SETA = 5,
  SETV = 6,
  SETO = 7,
  MOVE = 8,
  ROTATE = 9,
  SETRV = 10,
  VEL = 11,
  HEAD = 12,
  DHEAD = 13,
  SAY = 15,
  JOYINFO = 17,
  CONFIG = 18,
  ENCODER = 19,
  RVEL = 21,
  SETRA = 23,
  SONAR = 28,
  STOP = 29,
  DIGOUT = 30,
  VEL2 = 32,
  ADSEL = 35,
  IOREQUEST = 40,
  TTY2 = 42,
  GETAUX = 43,
  BUMPSTALL = 44,
  HOSTBAUD = 50,
  AUX1BAUD = 51,
  AUX2BAUD = 52,
  AUX3BAUD = 53,
  ESTOP = 55,
  TTY3 = 66,
  GETAUX2 = 67,
  ROTKP = 82,
  ROTKV = 83,
  ROTKI = 84,
  TRANSKP = 85,
  TRANSKV = 86,
  TRANSKI = 87,
  REVCOUNT = 88,
  DRIFTFACTOR = 89,
  SOUND = 90,
  PLAYLIST = 91,
  SOUNDTOG = 92,
  TICKSMM = 93,
};

// Name of a command number for logs ("VEL", "?42").
std::string commandName(uint8_t command);

// HOSTBAUD code for a baud rate (0=9600 ... 4=115200), or nullopt if the firmware has no code for it.
std::optional<int> hostBaudCode(int baud);
int baudForHostBaudCode(int code);  // 0 if unknown

// 16-bit checksum over the command/type byte and the payload (big-endian word sum, odd byte XOR-ed in).
uint16_t checksum(const uint8_t* data, size_t size);

// Builds a whole packet (header, count, command/type, payload, checksum). Throws std::length_error when the
// packet would exceed MAX_BUILT_PACKET_BYTES.
Bytes buildPacket(uint8_t command_or_type, const uint8_t* payload, size_t payload_size);
inline Bytes buildPacket(uint8_t command_or_type, const Bytes& payload)
{
  return buildPacket(command_or_type, payload.data(), payload.size());
}

// Command with no argument (SYNC0/1/2, PULSE, bare OPEN/CLOSE, SETO, STOP).
Bytes encodeBare(uint8_t command);
// Command with an integer argument: 0x3B + value for value >= 0, 0x1B + |value| otherwise.
// Throws std::out_of_range outside [-32767, 65535] (the firmware reads 16 bits).
Bytes encodeInt(uint8_t command, int value);
// Command with a string argument: 0x2B, length byte, characters, and a trailing NUL if append_nul (ARIA comStr).
Bytes encodeString(uint8_t command, const std::string& text, bool append_nul);
// VEL2: right wheel in the low byte, left in the high byte, each a signed 8-bit count of divisor mm/s.
// Wheel speeds are rounded and clamped to +-127 units; sent ARIA style (0x1B + magnitude when the word is < 0).
Bytes encodeVel2(double left_mm_s, double right_mm_s, int divisor);

// A received packet, pointing into the parser's buffer (valid only inside the callback).
struct PacketView
{
  uint8_t type = 0;
  const uint8_t* payload = nullptr;  // bytes after the type byte, without the checksum
  size_t size = 0;
};

// Integer argument of a received command (robot side). Returns the value: 0x3B -> unsigned 16-bit pattern,
// 0x1B -> minus the magnitude. nullopt if the payload has no well-formed integer argument.
std::optional<int> decodeIntArg(const PacketView& packet);
// String argument (0x2B, length, characters); nullopt if malformed.
std::optional<std::string> decodeStringArg(const PacketView& packet);

// Little-endian readers and writers used by the SIP / CONFIG codecs.
inline uint16_t readU16(const uint8_t* p)
{
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline int16_t readS16(const uint8_t* p)
{
  return static_cast<int16_t>(readU16(p));
}
inline void appendU16(Bytes* out, uint16_t value)
{
  out->push_back(static_cast<uint8_t>(value & 0xFF));
  out->push_back(static_cast<uint8_t>(value >> 8));
}

}  // namespace protocol
}  // namespace amigobot_driver
