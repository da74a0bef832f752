#include "firmware/app/sequence_store.hpp"

#include "firmware/core/crc.hpp"
#include "firmware/core/endian.hpp"

namespace swarmsat::app {
namespace {

constexpr size_t kCrcOffset = kSequenceRecordSize - 4;

}  // namespace

void encode_sequence_record(uint32_t last_accepted, uint8_t out[kSequenceRecordSize]) {
  store_le32(out + 0, kSequenceRecordMagic);
  out[4] = kSequenceRecordVersion;
  out[5] = 0;
  out[6] = 0;
  out[7] = 0;
  store_le32(out + 8, last_accepted);
  store_le32(out + kCrcOffset, crc32(out, kCrcOffset));
}

bool decode_sequence_record(const uint8_t in[kSequenceRecordSize], uint32_t& last_accepted) {
  if (load_le32(in) != kSequenceRecordMagic || in[4] != kSequenceRecordVersion) return false;
  if (in[5] != 0 || in[6] != 0 || in[7] != 0) return false;
  if (crc32(in, kCrcOffset) != load_le32(in + kCrcOffset)) return false;
  last_accepted = load_le32(in + 8);
  return true;
}

Status SequenceStore::load() {
  ready_ = false;
  bool have = false;
  uint32_t best = 0;
  int best_slot = -1;
  Status error = Status::ok;
  for (int slot = 0; slot < 2; ++slot) {
    uint8_t buf[kSequenceRecordSize];
    const Status s = region_.read(slot, buf, sizeof(buf));
    if (s != Status::ok) {
      error = s;
      continue;
    }
    uint32_t v = 0;
    if (!decode_sequence_record(buf, v)) continue;
    if (!have || v > best) {
      best = v;
      best_slot = slot;
      have = true;
    }
  }
  // A copy that could not be read might have held the larger value: do not
  // guess, stay not ready.
  if (error != Status::ok) return error;
  last_ = have ? best : 0;
  newest_slot_ = best_slot;
  ready_ = true;
  return have ? Status::ok : Status::no_device;
}

Status SequenceStore::persist(uint32_t sequence) {
  if (!ready_ || sequence <= last_) return Status::invalid_argument;
  uint8_t buf[kSequenceRecordSize];
  encode_sequence_record(sequence, buf);
  int written = -1;
  // On failure the newest copy is untouched, so last_ and newest_slot_ stay
  // and the next persist goes over the damaged one again.
  const Status s = region_.write_over_older(newest_slot_, buf, sizeof(buf), &written);
  if (s != Status::ok) return s;
  last_ = sequence;
  newest_slot_ = written;
  return Status::ok;
}

}  // namespace swarmsat::app
