#include "firmware/app/boot_record.hpp"

#include "firmware/core/crc.hpp"
#include "firmware/core/endian.hpp"

namespace swarmsat::app {
namespace {

constexpr size_t kCrcOffset = kBootRecordSize - 4;

}  // namespace

void encode_boot_record(const BootRecord& r, uint32_t seq, uint8_t out[kBootRecordSize]) {
  store_le32(out + 0, kBootRecordMagic);
  out[4] = kBootRecordVersion;
  out[5] = static_cast<uint8_t>(r.reset_cause);
  out[6] = static_cast<uint8_t>(r.last_mode);
  // The clean-shutdown flag is the top bit of the reason byte.
  out[7] = static_cast<uint8_t>(static_cast<uint8_t>(r.last_reason) | (r.clean_shutdown ? 0x80 : 0));
  store_le32(out + 8, seq);
  store_le32(out + 12, r.boot_count);
  store_le32(out + kCrcOffset, crc32(out, kCrcOffset));
}

bool decode_boot_record(const uint8_t in[kBootRecordSize], BootRecord& r, uint32_t& seq) {
  if (load_le32(in) != kBootRecordMagic || in[4] != kBootRecordVersion) return false;
  if (crc32(in, kCrcOffset) != load_le32(in + kCrcOffset)) return false;
  if (in[5] > static_cast<uint8_t>(hal::ResetCause::lockup)) return false;
  if (in[6] >= kModeCount) return false;
  if ((in[7] & 0x7F) > static_cast<uint8_t>(ModeReason::downlink_timeout)) return false;
  r.reset_cause = static_cast<hal::ResetCause>(in[5]);
  r.last_mode = static_cast<Mode>(in[6]);
  r.last_reason = static_cast<ModeReason>(in[7] & 0x7F);
  r.clean_shutdown = (in[7] & 0x80) != 0;
  seq = load_le32(in + 8);
  r.boot_count = load_le32(in + 12);
  return true;
}

Result<BootRecord> BootRecordStore::load() {
  BootRecord best{};
  bool have = false;
  uint32_t best_seq = 0;
  Status last_error = Status::no_device;
  for (int slot = 0; slot < 2; ++slot) {
    uint8_t buf[kBootRecordSize];
    const Status s = region_.read(slot, buf, sizeof(buf));
    if (s != Status::ok) {
      last_error = s;
      continue;
    }
    BootRecord r{};
    uint32_t seq = 0;
    if (!decode_boot_record(buf, r, seq)) continue;
    // Serial-number comparison so the sequence may wrap.
    if (!have || static_cast<int32_t>(seq - best_seq) > 0) {
      best = r;
      best_seq = seq;
      newest_slot_ = slot;
      have = true;
    }
  }
  if (!have) {
    newest_slot_ = -1;
    return last_error;
  }
  seq_ = best_seq;
  return best;
}

Status BootRecordStore::save(const BootRecord& r) {
  uint8_t buf[kBootRecordSize];
  encode_boot_record(r, seq_ + 1, buf);
  int written = -1;
  const Status s = region_.write_over_older(newest_slot_, buf, sizeof(buf), &written);
  if (s != Status::ok) return s;
  ++seq_;
  newest_slot_ = written;
  return Status::ok;
}

}  // namespace swarmsat::app
