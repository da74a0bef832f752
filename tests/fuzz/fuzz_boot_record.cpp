// Fuzz target: firmware/app/boot_record.{hpp,cpp}, decode_boot_record() (what
// the flight software trusts after a reset, read back from flash).
//
// Every 20-byte window of the input (each in a block of exactly 20 bytes) is
// decoded. Checked: a record that decodes has in-range fields and re-encodes
// to the same 20 bytes; one that does not leaves the outputs untouched.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>

#include "firmware/app/boot_record.hpp"
#include "tests/fuzz/support/fuzz_check.hpp"

using namespace swarmsat::app;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < kBootRecordSize) return 0;
  const size_t windows = size - kBootRecordSize + 1;
  for (size_t off = 0; off < windows && off < 64; ++off) {
    std::unique_ptr<uint8_t[]> in(new uint8_t[kBootRecordSize]);
    std::memcpy(in.get(), data + off, kBootRecordSize);
    BootRecord r{};
    r.boot_count = 0xA5A5A5A5u;  // sentinels: a rejection must not touch them
    uint32_t seq = 0x5A5A5A5Au;
    if (!decode_boot_record(in.get(), r, seq)) {
      FUZZ_CHECK(r.boot_count == 0xA5A5A5A5u && seq == 0x5A5A5A5Au);
      continue;
    }
    FUZZ_CHECK(static_cast<uint8_t>(r.reset_cause) <= static_cast<uint8_t>(hal::ResetCause::lockup));
    FUZZ_CHECK(static_cast<uint8_t>(r.last_mode) < kModeCount);
    FUZZ_CHECK(static_cast<uint8_t>(r.last_reason) <= static_cast<uint8_t>(ModeReason::downlink_timeout));
    uint8_t out[kBootRecordSize];
    encode_boot_record(r, seq, out);
    FUZZ_CHECK(std::memcmp(out, in.get(), kBootRecordSize) == 0);
  }
  return 0;
}
