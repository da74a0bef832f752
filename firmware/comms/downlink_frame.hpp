// The bulk downlink's air frames (issue 5 item 5): the downlink_start
// command's arguments, the data packets and polls the satellite sends, and
// the signed burst acknowledgement the ground answers with. Pure codecs: no
// state, no allocation. Byte by byte, with the protocol and golden vectors:
// docs/formats/downlink.md. Tests: tests/unit/test_downlink_frame.cpp.
//
// Multi-byte fields are big-endian, as in the beacon and the commands.
//
// Data packet (19 + n bytes, n <= 236): satellite id, kind 0xD1, session
// (u32: the accepted downlink_start's sequence), burst (u16), index in the
// burst, packets in the burst, flags (bit 0: end of the range), covers_from
// and covers_to (u32 each: every record matching the session's filter with
// covers_from <= seq <= covers_to is in this packet or an earlier packet of
// the session), then whole log records
// as they are on flash (firmware/log/log_record.hpp: header + payload, CRC-32).
//
// Poll (9 bytes): satellite id, kind 0xD2, session, burst, packets in the
// burst: "I sent this burst and heard no ack: which of it did you get?".
//
// Ack (28 bytes): satellite id, kind 0xDA, session, burst, bitmap (u16: bit i
// = packet i of the burst received), flags (bit 0: stop the session), then
// the leftmost 16 bytes of HMAC-SHA-256(downlink_key, bytes 0..11), where
// downlink_key = HMAC-SHA-256(key, "swarmsat downlink v1"). An ack carries no
// sequence number (nothing is persisted per ack, so no flash wears per
// burst): it is fresh because the session number is a used-up command
// sequence and the satellite takes an ack only for the burst it just sent.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/comms/command_frame.hpp"
#include "firmware/core/result.hpp"

namespace swarmsat::comms {

inline constexpr uint8_t kDownlinkData = 0xD1;
inline constexpr uint8_t kDownlinkPoll = 0xD2;
inline constexpr uint8_t kDownlinkAck = 0xDA;

inline constexpr size_t kDownlinkMaxPacket = 255;  // the SX1276 FIFO
inline constexpr size_t kDownlinkDataHeaderSize = 19;
inline constexpr size_t kDownlinkMaxRecordBytes = kDownlinkMaxPacket - kDownlinkDataHeaderSize;  // 236
inline constexpr size_t kDownlinkPollSize = 9;
inline constexpr size_t kDownlinkAckSignedSize = 12;
inline constexpr size_t kDownlinkAckSize = kDownlinkAckSignedSize + kCommandTagSize;  // 28
inline constexpr uint8_t kDownlinkMaxBurst = 16;  // the ack's bitmap

inline constexpr uint8_t kDownlinkFlagEnd = 0x01;   // data: nothing matches after covers_to
inline constexpr uint8_t kDownlinkFlagStop = 0x01;  // ack: end the session now

// downlink_start's 18 argument bytes: which records, by type and by ranges
// of sequence and of spacecraft time (seconds), all inclusive.
struct DownlinkRequest {
  uint16_t types = 0;  // flight_log::type_bit() of each wanted type; bit 0 unused
  uint32_t seq_first = 0;
  uint32_t seq_last = 0xFFFFFFFFu;
  uint32_t t_first_s = 0;
  uint32_t t_last_s = 0xFFFFFFFFu;
};
inline constexpr size_t kDownlinkRequestSize = 18;
void encode_downlink_request(const DownlinkRequest& r, uint8_t out[kDownlinkRequestSize]);
DownlinkRequest decode_downlink_request(const uint8_t in[kDownlinkRequestSize]);
// types non-zero without bit 0, seq_first <= seq_last, t_first <= t_last.
bool downlink_request_valid(const DownlinkRequest& r);

struct DownlinkDataHeader {
  uint8_t satellite_id = 0;
  uint32_t session = 0;
  uint16_t burst = 0;
  uint8_t index = 0;  // 0 .. count-1
  uint8_t count = 0;  // 1 .. kDownlinkMaxBurst
  uint8_t flags = 0;
  uint32_t covers_from = 0;
  uint32_t covers_to = 0;
};
// Writes the 19 header bytes.
void encode_downlink_data_header(const DownlinkDataHeader& h, uint8_t out[kDownlinkDataHeaderSize]);
// invalid_argument unless the packet is 19..255 bytes of kind 0xD1 with
// index < count <= 16 and covers_from <= covers_to. The records (bytes 19..)
// are the caller's to walk (flight_log::decode_record).
Result<DownlinkDataHeader> decode_downlink_data_header(const uint8_t* in, size_t len);

struct DownlinkPoll {
  uint8_t satellite_id = 0;
  uint32_t session = 0;
  uint16_t burst = 0;
  uint8_t count = 0;
};
void encode_downlink_poll(const DownlinkPoll& p, uint8_t out[kDownlinkPollSize]);
Result<DownlinkPoll> decode_downlink_poll(const uint8_t* in, size_t len);

struct DownlinkAck {
  uint8_t satellite_id = 0;
  uint32_t session = 0;
  uint16_t burst = 0;
  uint16_t bitmap = 0;
  uint8_t flags = 0;
};
// HMAC-SHA-256(key, "swarmsat downlink v1"), 32 bytes.
void derive_downlink_key(KeyRef key, uint8_t out[32]);
// Signs with the derived key (pass the derived 32 bytes, not the command key).
Result<size_t> encode_downlink_ack(const DownlinkAck& a, KeyRef downlink_key, uint8_t* out, size_t cap);
// invalid_argument for a wrong length or kind, crc_error for a bad tag
// (compared in constant time).
Result<DownlinkAck> verify_downlink_ack(const uint8_t* in, size_t len, KeyRef downlink_key);

}  // namespace swarmsat::comms
