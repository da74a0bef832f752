// Fuzz target: firmware/comms/beacon.{hpp,cpp}, the V-R3x beacon codec (the
// parser that faces the radio).
//
// decode_beacon() gets the whole input (so wrong lengths are exercised) and,
// when there are at least 45 bytes, the first 45 in a block of exactly that
// size, with the flown ids and with a list taken from the input. Checked: a
// packet that decodes re-encodes to the same 45 bytes (every valid packet
// does: tests/unit/test_beacon.cpp, AnyValidPacketDecodesAndReencodesByteForByte),
// its check byte is beacon_check_byte(), the summary kind agrees with the
// selector, and rejections are the documented statuses in the documented order.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "firmware/comms/beacon.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat::comms;
using hal::Status;

namespace {

void one(const uint8_t* p, size_t len, std::span<const uint8_t> ids, bool default_ids) {
  auto r = default_ids ? decode_beacon(p, len) : decode_beacon(p, len, ids);
  if (len != kBeaconSize) {
    FUZZ_CHECK(r.status() == Status::invalid_argument);
    return;
  }
  bool known = false;
  for (uint8_t id : ids) known = known || id == p[1];
  if (!known) {
    FUZZ_CHECK(r.status() == Status::no_device);
    return;
  }
  if (beacon_check_byte(p) != p[kBeaconCheckOffset]) {
    FUZZ_CHECK(r.status() == Status::crc_error);
    return;
  }
  FUZZ_CHECK(r.ok());
  const Beacon& b = r.value();
  FUZZ_CHECK(b.satellite_id == p[1]);
  FUZZ_CHECK(b.summary.selector == p[31]);
  FUZZ_CHECK(b.summary.kind == summary_kind_for(b.summary.selector));
  FUZZ_CHECK(std::memcmp(b.summary.raw, p + kBeaconSummaryOffset, kBeaconSummarySize) == 0);
  uint8_t out[kBeaconSize];
  std::memset(out, 0xEE, sizeof(out));
  FUZZ_CHECK(encode_beacon(b, out) == Status::ok);
  FUZZ_CHECK(std::memcmp(out, p, kBeaconSize) == 0);  // byte-for-byte round trip
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  {
    std::vector<uint8_t> whole(data, data + size);  // exact-size block
    one(size ? whole.data() : nullptr, size, kVr3xSatelliteIds, true);
    if (size == 0) FUZZ_CHECK(decode_beacon(nullptr, kBeaconSize).status() == Status::invalid_argument);
  }
  if (size < kBeaconSize) return 0;
  std::vector<uint8_t> pkt(data, data + kBeaconSize);
  one(pkt.data(), kBeaconSize, kVr3xSatelliteIds, true);
  // A configured id list: the bytes after the packet (up to 8), and the empty list.
  const size_t nids = size - kBeaconSize < 8 ? size - kBeaconSize : 8;
  std::vector<uint8_t> ids(data + kBeaconSize, data + kBeaconSize + nids);
  one(pkt.data(), kBeaconSize, std::span<const uint8_t>(ids.data(), ids.size()), false);
  return 0;
}
