// firmware/app/boot_record.hpp: the codec (golden vectors, rejection of bad
// input), the two-slot store, and the property the store exists for: a power
// cut at any byte of a save never loses the record.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/app/boot_record.hpp"
#include "hal/crc.hpp"
#include "port_host/sim/devices/nor_flash.hpp"
#include "support/fake_hal.hpp"
#include "support/nor_storage.hpp"

namespace {

using swarmsat::Status;
using swarmsat::app::BootRecord;
using swarmsat::app::BootRecordStore;
using swarmsat::app::decode_boot_record;
using swarmsat::app::encode_boot_record;
using swarmsat::app::kBootRecordSize;
using swarmsat::app::Mode;
using swarmsat::app::ModeReason;
using swarmsat::sim::NorFlashArray;
using swarmsat::sim::NorGeometry;
using swarmsat::sim::NorResult;
using swarmsat::test::FakeStorage;
using Bytes = std::array<uint8_t, kBootRecordSize>;

BootRecord make(uint32_t boot, hal::ResetCause cause, Mode mode, ModeReason why, bool clean) {
  BootRecord r;
  r.boot_count = boot;
  r.reset_cause = cause;
  r.last_mode = mode;
  r.last_reason = why;
  r.clean_shutdown = clean;
  return r;
}

bool same(const BootRecord& a, const BootRecord& b) {
  return a.boot_count == b.boot_count && a.reset_cause == b.reset_cause &&
         a.last_mode == b.last_mode && a.last_reason == b.last_reason &&
         a.clean_shutdown == b.clean_shutdown;
}

Bytes encode(const BootRecord& r, uint32_t seq) {
  Bytes b{};
  encode_boot_record(r, seq, b.data());
  return b;
}

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// Sets byte i and recomputes the CRC, so a decode failure is the field check's.
Bytes patched(Bytes b, size_t i, uint8_t v) {
  b[i] = v;
  const uint32_t crc = hal::crc32(b.data(), 16);
  for (int k = 0; k < 4; ++k) b[16 + k] = static_cast<uint8_t>(crc >> (8 * k));
  return b;
}

// ------------------------------------------------------------------ the codec

TEST(BootRecordCodec, GoldenVector) {
  const BootRecord r = make(0x01020304, hal::ResetCause::watchdog, Mode::low_power,
                            ModeReason::battery_low, true);
  const Bytes got = encode(r, 0x0A0B0C0D);
  // Derived by hand from the layout in boot_record.cpp; the CRC-32 of the
  // first 16 bytes (zlib.crc32) is 0x663F2B80.
  const Bytes want = {0x53, 0x57, 0x42, 0x52,  // magic "SWBR", 0x52425753 LE
                      0x01,                    // version
                      0x04,                    // reset cause: watchdog
                      0x02,                    // last mode: low_power
                      0x85,                    // reason battery_low (5) | clean (0x80)
                      0x0D, 0x0C, 0x0B, 0x0A,  // seq LE
                      0x04, 0x03, 0x02, 0x01,  // boot count LE
                      0x80, 0x2B, 0x3F, 0x66};  // CRC-32 LE
  EXPECT_EQ(got, want);
  // Field by field against the layout.
  EXPECT_EQ(le32(&got[0]), swarmsat::app::kBootRecordMagic);
  EXPECT_EQ(got[4], swarmsat::app::kBootRecordVersion);
  EXPECT_EQ(got[5], static_cast<uint8_t>(hal::ResetCause::watchdog));
  EXPECT_EQ(got[6], static_cast<uint8_t>(Mode::low_power));
  EXPECT_EQ(got[7] & 0x7F, static_cast<uint8_t>(ModeReason::battery_low));
  EXPECT_EQ(got[7] & 0x80, 0x80);
  EXPECT_EQ(le32(&got[8]), 0x0A0B0C0Du);
  EXPECT_EQ(le32(&got[12]), 0x01020304u);
  EXPECT_EQ(le32(&got[16]), hal::crc32(got.data(), 16));
}

TEST(BootRecordCodec, GoldenVectorOfTheDefaultRecord) {
  const Bytes want = {0x53, 0x57, 0x42, 0x52, 0x01, 0x00, 0x00, 0x01, 0x01, 0x00,
                      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3F, 0x35, 0xC7, 0x91};
  EXPECT_EQ(encode(BootRecord{}, 1), want);
}

TEST(BootRecordCodec, RoundTripsEveryFieldValue) {
  for (uint8_t c = 0; c <= static_cast<uint8_t>(hal::ResetCause::lockup); ++c)
    for (uint8_t m = 0; m < swarmsat::app::kModeCount; ++m)
      for (uint8_t w = 0; w <= static_cast<uint8_t>(ModeReason::downlink_timeout); ++w)
        for (bool clean : {false, true}) {
          const BootRecord r = make(0xFFFFFFF0u + c, static_cast<hal::ResetCause>(c),
                                    static_cast<Mode>(m), static_cast<ModeReason>(w), clean);
          const uint32_t seq = 0x80000000u + m * 100u + w;
          const Bytes b = encode(r, seq);
          BootRecord back;
          uint32_t back_seq = 0;
          ASSERT_TRUE(decode_boot_record(b.data(), back, back_seq));
          EXPECT_TRUE(same(r, back));
          EXPECT_EQ(back_seq, seq);
        }
}

TEST(BootRecordCodec, RejectsBadMagicVersionAndCrc) {
  const Bytes good = encode(make(5, hal::ResetCause::software, Mode::nominal, ModeReason::boot, true), 9);
  BootRecord r;
  uint32_t seq = 0;
  ASSERT_TRUE(decode_boot_record(good.data(), r, seq));
  for (size_t i = 0; i < 4; ++i)
    EXPECT_FALSE(decode_boot_record(patched(good, i, good[i] ^ 0x01).data(), r, seq)) << "magic " << i;
  EXPECT_FALSE(decode_boot_record(patched(good, 4, 0).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 4, 2).data(), r, seq));
  // Any single bit flip anywhere, CRC left as it was.
  for (size_t bit = 0; bit < kBootRecordSize * 8; ++bit) {
    Bytes b = good;
    b[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_FALSE(decode_boot_record(b.data(), r, seq)) << "bit " << bit;
  }
  // Erased and zeroed flash are not records.
  Bytes ff;
  ff.fill(0xFF);
  EXPECT_FALSE(decode_boot_record(ff.data(), r, seq));
  Bytes zero{};
  EXPECT_FALSE(decode_boot_record(zero.data(), r, seq));
}

TEST(BootRecordCodec, RejectsOutOfRangeFieldsWithAValidCrc) {
  const Bytes good = encode(BootRecord{}, 1);
  BootRecord r;
  uint32_t seq = 0;
  // Highest valid values pass...
  EXPECT_TRUE(decode_boot_record(patched(good, 5, 6).data(), r, seq));  // lockup
  EXPECT_TRUE(decode_boot_record(patched(good, 6, 4).data(), r, seq));  // safe
  EXPECT_TRUE(decode_boot_record(patched(good, 7, 10).data(), r, seq));  // downlink_timeout
  EXPECT_TRUE(decode_boot_record(patched(good, 7, 0x8A).data(), r, seq));
  EXPECT_TRUE(r.clean_shutdown);
  EXPECT_EQ(r.last_reason, ModeReason::downlink_timeout);
  // ...one past them does not.
  EXPECT_FALSE(decode_boot_record(patched(good, 5, 7).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 5, 0xFF).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 6, 5).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 6, 0xFF).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 7, 11).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 7, 0x8B).data(), r, seq));
  EXPECT_FALSE(decode_boot_record(patched(good, 7, 0x7F).data(), r, seq));
}

// ------------------------------------------------------------------ the store

constexpr hal::StorageGeometry kGeo = {16384, 512, 8192};

struct Slot {
  bool valid = false;
  BootRecord rec;
  uint32_t seq = 0;
};

Slot read_slot(hal::Storage& st, uint32_t addr) {
  uint8_t buf[kBootRecordSize];
  Slot s;
  if (st.read(addr, buf, sizeof(buf)) == Status::ok) s.valid = decode_boot_record(buf, s.rec, s.seq);
  return s;
}

TEST(BootRecordStore, EmptyStorageIsAFirstBoot) {
  FakeStorage st(kGeo);
  BootRecordStore store(st, 0);
  auto r = store.load();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status(), Status::no_device);
}

TEST(BootRecordStore, StorageErrorIsReported) {
  FakeStorage st(kGeo);
  st.fail_all = true;
  BootRecordStore store(st, 0);
  EXPECT_EQ(store.load().status(), Status::io_error);
  EXPECT_EQ(store.save(BootRecord{}), Status::io_error);
  EXPECT_EQ(store.write_failures(), 1u);
}

TEST(BootRecordStore, SavesAlternateSlotsAndLoadPicksTheHighestSequence) {
  FakeStorage st(kGeo);
  BootRecordStore store(st, 0);
  ASSERT_FALSE(store.load().ok());
  const BootRecord a = make(1, hal::ResetCause::power_on, Mode::deploy, ModeReason::first_boot, false);
  const BootRecord b = make(1, hal::ResetCause::power_on, Mode::nominal, ModeReason::deploy_timer, false);
  const BootRecord c = make(1, hal::ResetCause::power_on, Mode::nominal, ModeReason::deploy_timer, true);
  ASSERT_EQ(store.save(a), Status::ok);
  EXPECT_EQ(store.sequence(), 1u);
  Slot s0 = read_slot(st, 0), s1 = read_slot(st, kGeo.erase_size);
  ASSERT_TRUE(s0.valid);
  EXPECT_FALSE(s1.valid);
  EXPECT_EQ(s0.seq, 1u);
  ASSERT_EQ(store.save(b), Status::ok);
  s0 = read_slot(st, 0);
  s1 = read_slot(st, kGeo.erase_size);
  ASSERT_TRUE(s0.valid && s1.valid);
  EXPECT_TRUE(same(s0.rec, a));  // the older copy is kept
  EXPECT_TRUE(same(s1.rec, b));
  EXPECT_EQ(s1.seq, 2u);
  ASSERT_EQ(store.save(c), Status::ok);
  s0 = read_slot(st, 0);
  EXPECT_TRUE(same(s0.rec, c));
  EXPECT_EQ(s0.seq, 3u);
  EXPECT_EQ(st.erases, 3u);

  BootRecordStore fresh(st, 0);
  auto r = fresh.load();
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(same(r.value(), c));
  EXPECT_EQ(fresh.sequence(), 3u);
  // The next save overwrites the older copy (b in slot 1), not c.
  ASSERT_EQ(fresh.save(a), Status::ok);
  EXPECT_TRUE(same(read_slot(st, 0).rec, c));
  EXPECT_TRUE(same(read_slot(st, kGeo.erase_size).rec, a));
  EXPECT_EQ(read_slot(st, kGeo.erase_size).seq, 4u);
}

void put_record(FakeStorage& st, uint32_t addr, const BootRecord& r, uint32_t seq) {
  ASSERT_EQ(st.erase(addr), Status::ok);
  const Bytes b = encode(r, seq);
  ASSERT_EQ(st.program(addr, b.data(), b.size()), Status::ok);
}

TEST(BootRecordStore, NewestMayBeInEitherSlot) {
  const BootRecord older = make(4, hal::ResetCause::power_on, Mode::nominal, ModeReason::boot, true);
  const BootRecord newer = make(5, hal::ResetCause::watchdog, Mode::safe, ModeReason::unexpected_reset, false);
  for (int newest_slot : {0, 1}) {
    FakeStorage st(kGeo);
    put_record(st, newest_slot * kGeo.erase_size, newer, 41);
    put_record(st, (1 - newest_slot) * kGeo.erase_size, older, 40);
    BootRecordStore store(st, 0);
    auto r = store.load();
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(same(r.value(), newer)) << "newest in slot " << newest_slot;
    EXPECT_EQ(store.sequence(), 41u);
    ASSERT_EQ(store.save(older), Status::ok);
    EXPECT_EQ(read_slot(st, newest_slot * kGeo.erase_size).seq, 41u);  // untouched
    EXPECT_EQ(read_slot(st, (1 - newest_slot) * kGeo.erase_size).seq, 42u);
  }
}

TEST(BootRecordStore, SequenceComparisonSurvivesWrapAround) {
  const BootRecord before = make(1, hal::ResetCause::power_on, Mode::nominal, ModeReason::boot, true);
  const BootRecord after = make(2, hal::ResetCause::power_on, Mode::low_power, ModeReason::battery_low, true);
  FakeStorage st(kGeo);
  put_record(st, 0, before, 0xFFFFFFFFu);
  put_record(st, kGeo.erase_size, after, 0);  // 0 follows 0xFFFFFFFF
  BootRecordStore store(st, 0);
  auto r = store.load();
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(same(r.value(), after));
}

TEST(BootRecordStore, CorruptNewestFallsBackToTheOlderCopy) {
  const BootRecord older = make(4, hal::ResetCause::power_on, Mode::nominal, ModeReason::boot, true);
  const BootRecord newer = make(5, hal::ResetCause::power_on, Mode::nominal, ModeReason::boot, false);
  FakeStorage st(kGeo);
  put_record(st, 0, older, 7);
  put_record(st, kGeo.erase_size, newer, 8);
  st.mem[kGeo.erase_size + 12] ^= 0x01;  // a bit of the boot count flips
  BootRecordStore store(st, 0);
  auto r = store.load();
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(same(r.value(), older));
  // The next save goes over the corrupt copy and carries on the sequence.
  ASSERT_EQ(store.save(newer), Status::ok);
  EXPECT_EQ(read_slot(st, 0).seq, 7u);
  EXPECT_EQ(read_slot(st, kGeo.erase_size).seq, 8u);
}

TEST(BootRecordStore, WorksAtANonZeroBase) {
  FakeStorage st({4 * 8192, 512, 8192});
  BootRecordStore store(st, 2 * 8192);
  ASSERT_EQ(store.save(BootRecord{}), Status::ok);
  ASSERT_EQ(store.save(BootRecord{}), Status::ok);
  EXPECT_TRUE(read_slot(st, 2 * 8192).valid);
  EXPECT_TRUE(read_slot(st, 3 * 8192).valid);
  EXPECT_FALSE(read_slot(st, 0).valid);
  EXPECT_FALSE(read_slot(st, 8192).valid);
}

TEST(BootRecordStore, RefusesARegionThatCannotHoldTwoCopies) {
  FakeStorage one_unit({8192, 512, 8192});
  EXPECT_EQ(BootRecordStore(one_unit, 0).save(BootRecord{}), Status::invalid_argument);
  FakeStorage st(kGeo);
  EXPECT_EQ(BootRecordStore(st, 512).save(BootRecord{}), Status::invalid_argument);  // misaligned
  EXPECT_EQ(BootRecordStore(st, 8192).save(BootRecord{}), Status::invalid_argument);  // past the end
  EXPECT_EQ(st.erases, 0u);
}

// Storage whose reads can be made to return one flipped bit.
class FlakyReadStorage final : public hal::Storage {
 public:
  explicit FlakyReadStorage(FakeStorage& inner) : inner_(inner) {}
  hal::StorageGeometry geometry() const override { return inner_.geometry(); }
  Status read(uint32_t addr, uint8_t* out, size_t len) override {
    const Status s = inner_.read(addr, out, len);
    if (s == Status::ok && flip && len) out[len - 1] ^= 0x01;
    return s;
  }
  Status program(uint32_t addr, const uint8_t* data, size_t len) override {
    return inner_.program(addr, data, len);
  }
  Status erase(uint32_t addr) override { return inner_.erase(addr); }
  bool flip = false;

 private:
  FakeStorage& inner_;
};

TEST(BootRecordStore, SaveReadsBackAndReportsAMismatch) {
  FakeStorage inner(kGeo);
  FlakyReadStorage st(inner);
  BootRecordStore store(st, 0);
  ASSERT_EQ(store.save(BootRecord{}), Status::ok);
  st.flip = true;
  EXPECT_EQ(store.save(BootRecord{}), Status::io_error);
  EXPECT_EQ(store.write_failures(), 1u);
  EXPECT_EQ(store.sequence(), 1u);  // the failed save did not count
  st.flip = false;
  ASSERT_EQ(store.save(BootRecord{}), Status::ok);
  EXPECT_EQ(store.sequence(), 2u);
}

// ------------------------------------------------------- power-cut injection

using swarmsat::test::NorStorage;

TEST(NorStorageAdapter, HasNorSemantics) {
  NorFlashArray a(NorGeometry{1024, 64, 256});
  NorStorage st(a);
  const uint8_t zero = 0x00, one = 0xFF;
  ASSERT_EQ(st.program(0, &zero, 1), Status::ok);
  EXPECT_EQ(st.program(0, &one, 1), Status::not_erased);
  uint8_t back = 0xAA;
  ASSERT_EQ(st.read(0, &back, 1), Status::ok);
  EXPECT_EQ(back, 0x00);
  a.arm_power_cut(0);
  EXPECT_EQ(st.erase(0), Status::io_error);
  EXPECT_EQ(st.read(0, &back, 1), Status::io_error);
  EXPECT_EQ(st.program(2, &zero, 1), Status::io_error);
  a.restore_power();
  EXPECT_EQ(st.erase(0), Status::ok);
}

struct CutCounts {
  int loaded_old = 0;
  int loaded_new = 0;
  int new_despite_cut = 0;
};

// Leaves A as the newest copy and an older record Y in the slot the next
// save will overwrite (slot `target_slot`).
void prepare(NorStorage& st, int target_slot, const BootRecord& z, const BootRecord& y,
             const BootRecord& a) {
  BootRecordStore store(st, 0);
  EXPECT_FALSE(store.load().ok());
  if (target_slot == 1) {
    EXPECT_EQ(store.save(z), Status::ok);  // slot 0
    EXPECT_EQ(store.save(y), Status::ok);  // slot 1
    EXPECT_EQ(store.save(a), Status::ok);  // slot 0
  } else {
    EXPECT_EQ(store.save(y), Status::ok);  // slot 0
    EXPECT_EQ(store.save(a), Status::ok);  // slot 1
  }
}

// For every n in [0, one save's work]: from the prepared state, cut the power
// after n bytes of saving B, restore it, and boot a fresh store. With
// `seed_per_cut` every n gets its own array seed (so its own damage to the
// interrupted byte); otherwise one prepared array is copied for every n.
CutCounts sweep_power_cuts(const NorGeometry& g, uint64_t seed, int target_slot,
                           bool seed_per_cut = true) {
  const BootRecord z = make(10, hal::ResetCause::power_on, Mode::deploy, ModeReason::first_boot, true);
  const BootRecord y = make(11, hal::ResetCause::power_on, Mode::nominal, ModeReason::deploy_timer, true);
  const BootRecord a = make(12, hal::ResetCause::external, Mode::low_power, ModeReason::battery_low, true);
  const BootRecord b = make(13, hal::ResetCause::watchdog, Mode::safe, ModeReason::unexpected_reset, false);
  const BootRecord c = make(14, hal::ResetCause::software, Mode::nominal, ModeReason::safe_dwell_elapsed, false);
  const uint64_t total = g.erase_size + kBootRecordSize;
  const uint32_t target = static_cast<uint32_t>(target_slot) * g.erase_size;
  const uint32_t other = g.erase_size - target;
  CutCounts counts;

  NorFlashArray prepared(g, seed);
  if (!seed_per_cut) {
    NorStorage st(prepared);
    prepare(st, target_slot, z, y, a);
  }

  for (uint64_t n = 0; n <= total; ++n) {
    SCOPED_TRACE(testing::Message() << "seed " << seed << " target slot " << target_slot
                                    << " cut after " << n << " of " << total << " bytes");
    NorFlashArray flash = seed_per_cut ? NorFlashArray(g, seed * 1000003u + n) : prepared;
    NorStorage st(flash);
    if (seed_per_cut) prepare(st, target_slot, z, y, a);
    BootRecordStore store(st, 0);
    EXPECT_TRUE(store.load().ok());
    const uint32_t seq_a = store.sequence();
    EXPECT_TRUE(same(read_slot(st, target).rec, y));
    EXPECT_TRUE(same(read_slot(st, other).rec, a));

    const uint64_t work_before = flash.work_bytes();
    flash.arm_power_cut(n);
    const Status saved = store.save(b);
    EXPECT_EQ(saved == Status::ok, n >= total);
    EXPECT_EQ(flash.power_lost(), n < total);
    EXPECT_EQ(flash.work_bytes() - work_before, n < total ? n : total);
    flash.restore_power();

    BootRecordStore rebooted(st, 0);
    auto loaded = rebooted.load();
    if (!loaded.ok()) {
      ADD_FAILURE() << "the boot record was lost";
      continue;
    }
    const bool is_a = same(loaded.value(), a);
    const bool is_b = same(loaded.value(), b);
    EXPECT_TRUE(is_a || is_b) << "loaded neither the last good record nor the new one";
    if (n >= total) {
      EXPECT_TRUE(is_b);
    }
    if (is_a) {
      ++counts.loaded_old;
      EXPECT_EQ(rebooted.sequence(), seq_a);
    }
    if (is_b) {
      ++counts.loaded_new;
      EXPECT_EQ(rebooted.sequence(), seq_a + 1);
      if (n < total) {
        // Only when the very last byte was interrupted and all its bits landed.
        ++counts.new_despite_cut;
        EXPECT_EQ(n, total - 1);
      }
    }
    // The node saves again after the reboot: it must go over the damaged
    // (or older) copy and keep the one it just loaded.
    const uint32_t loaded_addr = is_b ? target : other;
    EXPECT_EQ(rebooted.save(c), Status::ok);
    BootRecordStore again(st, 0);
    auto after = again.load();
    EXPECT_TRUE(after.ok());
    EXPECT_TRUE(same(after.value_or(BootRecord{}), c));
    EXPECT_TRUE(same(read_slot(st, loaded_addr).rec, loaded.value()));
  }
  return counts;
}

TEST(BootRecordPowerCut, EveryByteOfASaveSmallSectorsSeveralSeedsBothSlots) {
  const NorGeometry g{1024, 64, 256};
  for (uint64_t seed = 1; seed <= 6; ++seed)
    for (int slot : {0, 1}) {
      const CutCounts c = sweep_power_cuts(g, seed, slot);
      EXPECT_EQ(c.loaded_old + c.loaded_new, static_cast<int>(g.erase_size + kBootRecordSize + 1));
      EXPECT_GE(c.loaded_new, 1);  // at least the uninterrupted save
      EXPECT_LE(c.new_despite_cut, 1);
    }
}

TEST(BootRecordPowerCut, EveryByteOfASaveOnTheSimulatorsNvmGeometry) {
  const NorGeometry g{};  // what the simulator gives a node: 16 KiB, 8 KiB sectors
  ASSERT_EQ(g.erase_size, 8192u);
  for (int slot : {0, 1}) {
    const CutCounts c = sweep_power_cuts(g, 7, slot, /*seed_per_cut=*/false);
    EXPECT_EQ(c.loaded_old + c.loaded_new, static_cast<int>(g.erase_size + kBootRecordSize + 1));
  }
}

TEST(BootRecordPowerCut, SameStoreRetriesOverTheDamagedSlotAfterPowerReturns) {
  const NorGeometry g{1024, 64, 256};
  const BootRecord a = make(1, hal::ResetCause::power_on, Mode::nominal, ModeReason::boot, true);
  const BootRecord b = make(2, hal::ResetCause::power_on, Mode::safe, ModeReason::ground_command, false);
  const BootRecord c = make(3, hal::ResetCause::power_on, Mode::nominal, ModeReason::ground_command, false);
  const uint64_t total = g.erase_size + kBootRecordSize;
  for (uint64_t n = 0; n <= total; ++n) {
    SCOPED_TRACE(testing::Message() << "cut after " << n);
    NorFlashArray flash(g, 99 + n);
    NorStorage st(flash);
    BootRecordStore store(st, 0);
    ASSERT_EQ(store.save(a), Status::ok);  // slot 0
    flash.arm_power_cut(n);
    const Status sb = store.save(b);  // slot 1, maybe cut
    flash.restore_power();
    ASSERT_EQ(store.save(c), Status::ok);
    // A failed save leaves a in slot 0 and c goes to slot 1; a good one moved on.
    const uint32_t c_addr = sb == Status::ok ? 0 : g.erase_size;
    EXPECT_TRUE(same(read_slot(st, c_addr).rec, c));
    EXPECT_TRUE(same(read_slot(st, g.erase_size - c_addr).rec, sb == Status::ok ? b : a));
    BootRecordStore rebooted(st, 0);
    auto r = rebooted.load();
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(same(r.value(), c));
    EXPECT_EQ(store.write_failures(), sb == Status::ok ? 0u : 1u);
  }
}

}  // namespace
