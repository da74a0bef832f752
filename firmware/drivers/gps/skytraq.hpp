// SkyTraq binary protocol (Venus8 / S1216, hardware-facts §4.1): framing,
// checksum and the input messages the driver sends. Pure functions on byte
// buffers, no state; the stream parser (gps_parser.hpp) decodes the output
// messages.
//
//   A0 A1 | PL_hi PL_lo | MsgID body... (PL bytes) | CS | 0D 0A
//
// PL counts the message ID and body; CS is the XOR of those PL bytes.
// Multi-byte fields are big-endian. docs/formats/gps.md has the details.
#pragma once
#include <cstddef>
#include <cstdint>

namespace swarmsat::drivers::skytraq {

inline constexpr uint8_t kSync1 = 0xA0;
inline constexpr uint8_t kSync2 = 0xA1;
inline constexpr uint8_t kEnd1 = 0x0D;
inline constexpr uint8_t kEnd2 = 0x0A;
inline constexpr size_t kOverhead = 7;  // sync 2 + length 2 + CS 1 + end 2

// Input (host -> receiver) message IDs.
inline constexpr uint8_t kQueryVersion = 0x02;
inline constexpr uint8_t kFactoryDefaults = 0x04;
inline constexpr uint8_t kConfigureSerial = 0x05;
inline constexpr uint8_t kConfigureNmea = 0x08;
inline constexpr uint8_t kConfigureMessageType = 0x09;
inline constexpr uint8_t kConfigurePowerMode = 0x0C;
inline constexpr uint8_t kConfigureUpdateRate = 0x0E;
// Output (receiver -> host) message IDs.
inline constexpr uint8_t kVersionReply = 0x80;
inline constexpr uint8_t kAck = 0x83;
inline constexpr uint8_t kNack = 0x84;
inline constexpr uint8_t kNavData = 0xA8;
inline constexpr uint16_t kNavDataLength = 59;  // PL of 0xA8, message ID included

// Where a configuration is kept (the attribute byte of most commands).
enum class Attribute : uint8_t { ram = 0, ram_and_flash = 1 };
enum class MessageType : uint8_t { none = 0, nmea = 1, binary = 2 };
enum class PowerMode : uint8_t { normal = 0, power_save = 1 };

// XOR of `len` bytes.
constexpr uint8_t checksum(const uint8_t* p, size_t len) {
  uint8_t cs = 0;
  for (size_t i = 0; i < len; ++i) cs = static_cast<uint8_t>(cs ^ p[i]);
  return cs;
}

// Frames `payload` (message ID first, 1..65535 bytes) into `out`; returns the
// frame length, or 0 when the payload is empty or `cap` is too small.
size_t encode_frame(const uint8_t* payload, size_t len, uint8_t* out, size_t cap);

// Command payloads (message ID + body) into `out` (at least kMaxCommand
// bytes); each returns its length, 0 for an argument the receiver does not
// accept.
inline constexpr size_t kMaxCommand = 16;
size_t query_version(uint8_t* out);
size_t configure_message_type(MessageType type, Attribute attr, uint8_t* out);
// 1, 2, 4, 5, 8, 10 or 20 Hz (4 Hz and up need a faster baud rate than the
// 9600 default: 38400, and 115200 for 20 Hz).
size_t configure_update_rate(uint8_t hz, Attribute attr, uint8_t* out);
size_t configure_power_mode(PowerMode mode, Attribute attr, uint8_t* out);
// Interval (0 = off, n = every n fixes) of GGA, GSA, GSV, GLL, RMC, VTG, ZDA.
struct NmeaIntervals {
  uint8_t gga = 1, gsa = 1, gsv = 1, gll = 0, rmc = 1, vtg = 0, zda = 0;
};
size_t configure_nmea(const NmeaIntervals& iv, Attribute attr, uint8_t* out);

}  // namespace swarmsat::drivers::skytraq
