#include "firmware/comms/downlink_frame.hpp"

#include "firmware/core/endian.hpp"
#include "firmware/core/hmac.hpp"

namespace swarmsat::comms {
namespace {

constexpr uint8_t kDownlinkLabel[] = {'s', 'w', 'a', 'r', 'm', 's', 'a', 't', ' ', 'd',
                                      'o', 'w', 'n', 'l', 'i', 'n', 'k', ' ', 'v', '1'};

void encode_ack_body(const DownlinkAck& a, uint8_t out[kDownlinkAckSignedSize]) {
  out[0] = a.satellite_id;
  out[1] = kDownlinkAck;
  store_be32(out + 2, a.session);
  store_be16(out + 6, a.burst);
  store_be16(out + 8, a.bitmap);
  out[10] = a.flags;
  out[11] = 0;  // reserved
}

}  // namespace

void encode_downlink_request(const DownlinkRequest& r, uint8_t out[kDownlinkRequestSize]) {
  store_be16(out, r.types);
  store_be32(out + 2, r.seq_first);
  store_be32(out + 6, r.seq_last);
  store_be32(out + 10, r.t_first_s);
  store_be32(out + 14, r.t_last_s);
}

DownlinkRequest decode_downlink_request(const uint8_t in[kDownlinkRequestSize]) {
  return {load_be16(in), load_be32(in + 2), load_be32(in + 6), load_be32(in + 10), load_be32(in + 14)};
}

bool downlink_request_valid(const DownlinkRequest& r) {
  return r.types != 0 && (r.types & 1u) == 0 && r.seq_first <= r.seq_last && r.t_first_s <= r.t_last_s;
}

void encode_downlink_data_header(const DownlinkDataHeader& h, uint8_t out[kDownlinkDataHeaderSize]) {
  out[0] = h.satellite_id;
  out[1] = kDownlinkData;
  store_be32(out + 2, h.session);
  store_be16(out + 6, h.burst);
  out[8] = h.index;
  out[9] = h.count;
  out[10] = h.flags;
  store_be32(out + 11, h.covers_from);
  store_be32(out + 15, h.covers_to);
}

Result<DownlinkDataHeader> decode_downlink_data_header(const uint8_t* in, size_t len) {
  if (in == nullptr || len < kDownlinkDataHeaderSize || len > kDownlinkMaxPacket || in[1] != kDownlinkData)
    return Status::invalid_argument;
  DownlinkDataHeader h;
  h.satellite_id = in[0];
  h.session = load_be32(in + 2);
  h.burst = load_be16(in + 6);
  h.index = in[8];
  h.count = in[9];
  h.flags = in[10];
  h.covers_from = load_be32(in + 11);
  h.covers_to = load_be32(in + 15);
  if (h.count == 0 || h.count > kDownlinkMaxBurst || h.index >= h.count || h.covers_from > h.covers_to)
    return Status::invalid_argument;
  return h;
}

void encode_downlink_poll(const DownlinkPoll& p, uint8_t out[kDownlinkPollSize]) {
  out[0] = p.satellite_id;
  out[1] = kDownlinkPoll;
  store_be32(out + 2, p.session);
  store_be16(out + 6, p.burst);
  out[8] = p.count;
}

Result<DownlinkPoll> decode_downlink_poll(const uint8_t* in, size_t len) {
  if (in == nullptr || len != kDownlinkPollSize || in[1] != kDownlinkPoll) return Status::invalid_argument;
  DownlinkPoll p{in[0], load_be32(in + 2), load_be16(in + 6), in[8]};
  if (p.count == 0 || p.count > kDownlinkMaxBurst) return Status::invalid_argument;
  return p;
}

void derive_downlink_key(KeyRef key, uint8_t out[32]) {
  hmac_sha256(key.data, key.len, kDownlinkLabel, sizeof(kDownlinkLabel), out);
}

Result<size_t> encode_downlink_ack(const DownlinkAck& a, KeyRef downlink_key, uint8_t* out, size_t cap) {
  if (downlink_key.data == nullptr || downlink_key.len < kCommandMinKeySize) return Status::invalid_argument;
  if (out == nullptr || cap < kDownlinkAckSize) return Status::overflow;
  encode_ack_body(a, out);
  const Status s = hmac_sha256_truncated(downlink_key.data, downlink_key.len, out, kDownlinkAckSignedSize,
                                         out + kDownlinkAckSignedSize, kCommandTagSize);
  if (s != Status::ok) return s;
  return kDownlinkAckSize;
}

Result<DownlinkAck> verify_downlink_ack(const uint8_t* in, size_t len, KeyRef downlink_key) {
  if (in == nullptr || len != kDownlinkAckSize || in[1] != kDownlinkAck || downlink_key.data == nullptr ||
      downlink_key.len < kCommandMinKeySize)
    return Status::invalid_argument;
  if (!hmac_sha256_verify(downlink_key.data, downlink_key.len, in, kDownlinkAckSignedSize,
                          in + kDownlinkAckSignedSize, kCommandTagSize))
    return Status::crc_error;
  return DownlinkAck{in[0], load_be32(in + 2), load_be16(in + 6), load_be16(in + 8), in[10]};
}

}  // namespace swarmsat::comms
