// firmware/comms/command_auth.hpp and firmware/app/sequence_store.hpp: the
// verdict order, every rejection reason with the state shown unchanged (the
// sequence store's cells, its value, and every other counter), replay of an
// accepted frame, the sequence persisted before accept (a storage that fails
// the write rejects with storage_error and keeps the old sequence), and power
// cuts at every byte of a persist leaving either the old or the new sequence.
#include <gtest/gtest.h>

#include "support/test_key.hpp"

#include <cstdint>
#include <vector>

#include "firmware/app/sequence_store.hpp"
#include "firmware/comms/command_auth.hpp"
#include "firmware/comms/command_frame.hpp"
#include "firmware/comms/command_table.hpp"
#include "hal/crc.hpp"
#include "port_host/sim/devices/nor_flash.hpp"
#include "support/fake_hal.hpp"
#include "support/nor_storage.hpp"

namespace {

using namespace swarmsat::comms;
using swarmsat::Status;
using swarmsat::app::decode_sequence_record;
using swarmsat::app::encode_sequence_record;
using swarmsat::app::kSequenceRecordSize;
using swarmsat::app::SequenceStore;
using swarmsat::sim::NorFlashArray;
using swarmsat::sim::NorGeometry;
using swarmsat::sim::NorResult;
using swarmsat::test::FakeStorage;
using Bytes = std::vector<uint8_t>;

// The fixed test key (DESIGN.md §7: tests use a test key; flight keys come
// from a build-time file outside the repository).
using swarmsat::test::kTestKey;
constexpr KeyRef kKey = swarmsat::test::kTestKeyRef;
constexpr uint8_t kOtherKey[32] = {1, 2, 3};
constexpr uint8_t kSat = 0x3A;
constexpr hal::StorageGeometry kGeo = {16384, 512, 8192};

Bytes sign(uint8_t cmd, uint32_t seq, const Bytes& args, uint8_t sat = kSat, KeyRef key = kKey) {
  return swarmsat::test::sign_command(sat, cmd, seq, args, key);
}
Bytes ping(uint32_t seq) { return sign(static_cast<uint8_t>(CommandId::ping), seq, {}); }

// FakeStorage whose operations can be made to fail one kind at a time.
class FailingStorage final : public hal::Storage {
 public:
  explicit FailingStorage(FakeStorage& inner) : inner_(inner) {}
  hal::StorageGeometry geometry() const override { return inner_.geometry(); }
  Status read(uint32_t addr, uint8_t* out, size_t len) override {
    return fail_read ? Status::io_error : inner_.read(addr, out, len);
  }
  Status program(uint32_t addr, const uint8_t* data, size_t len) override {
    return fail_program ? Status::io_error : inner_.program(addr, data, len);
  }
  Status erase(uint32_t addr) override { return fail_erase ? Status::io_error : inner_.erase(addr); }
  bool fail_read = false, fail_program = false, fail_erase = false;

 private:
  FakeStorage& inner_;
};

struct Rig {
  FakeStorage mem{kGeo};
  FailingStorage st{mem};
  SequenceStore seq{st, 0};
  CommandAuthenticator auth{kKey, seq, kSat};
  Rig() { EXPECT_EQ(seq.load(), Status::no_device); }
};

struct Snapshot {
  Bytes cells;
  uint32_t last;
  RejectionCounters counters;
  uint32_t accepted;
};
Snapshot snap(const Rig& r) {
  return {r.mem.mem, r.seq.last_accepted(), r.auth.rejections(), r.auth.accepted()};
}

// After a rejection for `why`: only that counter and the total moved by one.
void expect_only_counter_moved(const Snapshot& before, const Rig& r, Reject why) {
  const Snapshot after = snap(r);
  EXPECT_EQ(after.cells, before.cells) << "storage changed";
  EXPECT_EQ(after.last, before.last);
  EXPECT_EQ(after.accepted, before.accepted);
  EXPECT_EQ(after.counters.total, before.counters.total + 1);
  for (size_t i = 0; i < kRejectReasonCount; ++i) {
    const auto reason = static_cast<Reject>(i);
    EXPECT_EQ(after.counters.of(reason), before.counters.of(reason) + (reason == why ? 1 : 0))
        << to_string(reason);
  }
}

void expect_rejected(Rig& r, const Bytes& frame, Reject why) {
  SCOPED_TRACE(to_string(why));
  const Snapshot before = snap(r);
  const Verdict v = r.auth.check(frame.data(), frame.size());
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, why) << "got " << to_string(v.reason);
  expect_only_counter_moved(before, r, why);
}

// ----------------------------------------------------------- authenticator

TEST(CommandAuth, AcceptsAndPersistsBeforeReturning) {
  Rig r;
  const Verdict v = r.auth.check(ping(5).data(), ping(5).size());
  ASSERT_TRUE(v.accepted);
  EXPECT_EQ(v.frame.sequence, 5u);
  EXPECT_EQ(v.frame.command_id, static_cast<uint8_t>(CommandId::ping));
  EXPECT_EQ(r.auth.accepted(), 1u);
  EXPECT_EQ(r.auth.rejections().total, 0u);
  // Already on storage when check() returned: a rebooted store reads it.
  SequenceStore rebooted(r.st, 0);
  ASSERT_EQ(rebooted.load(), Status::ok);
  EXPECT_EQ(rebooted.last_accepted(), 5u);
}

TEST(CommandAuth, EveryRejectionReasonChangesOnlyItsCounter) {
  Rig r;
  ASSERT_TRUE(r.auth.check(ping(10).data(), ping(10).size()).accepted);

  Bytes truncated = ping(11);
  truncated.pop_back();
  expect_rejected(r, truncated, Reject::malformed);
  expect_rejected(r, Bytes{}, Reject::malformed);
  Bytes claims_more = ping(11);
  claims_more[6] = 1;
  expect_rejected(r, claims_more, Reject::malformed);

  expect_rejected(r, sign(0x01, 11, {}, 0x3B), Reject::wrong_satellite);

  Bytes bad_tag = ping(11);
  bad_tag.back() ^= 0x01;
  expect_rejected(r, bad_tag, Reject::bad_tag);
  Bytes bad_seq = ping(11);
  bad_seq[5] ^= 0x01;  // header changed after signing
  expect_rejected(r, bad_seq, Reject::bad_tag);
  expect_rejected(r, sign(0x01, 11, {}, kSat, KeyRef{kOtherKey, sizeof(kOtherKey)}), Reject::bad_tag);

  expect_rejected(r, ping(10), Reject::replay);
  expect_rejected(r, ping(9), Reject::replay);
  expect_rejected(r, ping(0), Reject::replay);

  expect_rejected(r, sign(0x99, 11, {}), Reject::unknown_command);
  expect_rejected(r, sign(0x00, 11, {}), Reject::unknown_command);

  expect_rejected(r, sign(0x01, 11, {0x00}), Reject::bad_length);
  expect_rejected(r, sign(0x03, 11, {0x01, 0x00, 0x3C}), Reject::bad_length);

  expect_rejected(r, sign(0x03, 11, {0x01, 0, 0, 0, 5}), Reject::out_of_bounds);  // beacon 5 s
  expect_rejected(r, sign(0x03, 11, {0x09, 0, 0, 0, 30}), Reject::out_of_bounds);  // no such param
  expect_rejected(r, sign(0x02, 11, {0x00}), Reject::out_of_bounds);  // set_mode deploy

  r.st.fail_program = true;
  expect_rejected(r, ping(11), Reject::storage_error);
  r.st.fail_program = false;
  r.st.fail_erase = true;
  expect_rejected(r, ping(11), Reject::storage_error);
  r.st.fail_erase = false;

  for (size_t i = 0; i < kRejectReasonCount; ++i)
    EXPECT_GE(r.auth.rejections().of(static_cast<Reject>(i)), 1u) << to_string(static_cast<Reject>(i));
  // None of that used up 11.
  EXPECT_TRUE(r.auth.check(ping(11).data(), ping(11).size()).accepted);
}

TEST(CommandAuth, ReplayOfAnAcceptedFrameIsRejected) {
  Rig r;
  const Bytes f = sign(0x03, 42, {0x02, 0, 0, 0, 12});
  ASSERT_TRUE(r.auth.check(f.data(), f.size()).accepted);
  expect_rejected(r, f, Reject::replay);
  // Also after a reboot.
  SequenceStore seq2(r.st, 0);
  ASSERT_EQ(seq2.load(), Status::ok);
  CommandAuthenticator auth2(kKey, seq2, kSat);
  const Verdict v = auth2.check(f.data(), f.size());
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, Reject::replay);
}

TEST(CommandAuth, ChecksRunInTheDocumentedOrder) {
  Rig r;
  ASSERT_TRUE(r.auth.check(ping(10).data(), ping(10).size()).accepted);
  // Wrong satellite beats a bad tag.
  Bytes f = sign(0x01, 11, {}, 0x3B, KeyRef{kOtherKey, sizeof(kOtherKey)});
  expect_rejected(r, f, Reject::wrong_satellite);
  // A bad tag beats a replay (an attacker learns nothing about sequences).
  expect_rejected(r, sign(0x01, 3, {}, kSat, KeyRef{kOtherKey, sizeof(kOtherKey)}), Reject::bad_tag);
  // Replay beats table validation.
  expect_rejected(r, sign(0x99, 3, {}), Reject::replay);
  expect_rejected(r, sign(0x03, 3, {0x01, 0, 0, 0, 1}), Reject::replay);
  // Table validation beats storage.
  r.st.fail_program = true;
  expect_rejected(r, sign(0x99, 12, {}), Reject::unknown_command);
}

TEST(CommandAuth, FailedPersistRejectsAndKeepsTheOldSequence) {
  Rig r;
  ASSERT_TRUE(r.auth.check(ping(7).data(), ping(7).size()).accepted);
  r.st.fail_program = true;  // the erase succeeds, the program fails
  const Verdict v = r.auth.check(ping(8).data(), ping(8).size());
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, Reject::storage_error);
  EXPECT_EQ(r.seq.last_accepted(), 7u);
  EXPECT_EQ(r.seq.write_failures(), 1u);
  EXPECT_EQ(r.auth.accepted(), 1u);
  r.st.fail_program = false;
  SequenceStore rebooted(r.st, 0);
  ASSERT_EQ(rebooted.load(), Status::ok);
  EXPECT_EQ(rebooted.last_accepted(), 7u);
  // Once storage works the same frame is accepted (its number was not used).
  EXPECT_TRUE(r.auth.check(ping(8).data(), ping(8).size()).accepted);
  EXPECT_EQ(r.seq.last_accepted(), 8u);
}

TEST(CommandAuth, UnreadableStoreRefusesEverything) {
  FakeStorage mem(kGeo);
  FailingStorage st(mem);
  st.fail_read = true;
  SequenceStore seq(st, 0);
  EXPECT_EQ(seq.load(), Status::io_error);
  EXPECT_FALSE(seq.ready());
  CommandAuthenticator auth(kKey, seq, kSat);
  const Verdict v = auth.check(ping(1).data(), ping(1).size());
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, Reject::storage_error);
  EXPECT_EQ(mem.erases + mem.programs, 0u);
}

TEST(CommandAuth, AShortKeyAuthenticatesNothing) {
  FakeStorage mem(kGeo);
  SequenceStore seq(mem, 0);
  (void)seq.load();
  CommandAuthenticator auth(KeyRef{kTestKey, 8}, seq, kSat);
  // A frame signed with the same 8 bytes cannot be built (encode refuses),
  // and one signed with the full key fails.
  const Verdict v = auth.check(ping(1).data(), ping(1).size());
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, Reject::bad_tag);
}

TEST(CommandAuth, EveryCommandInTheTableCanBeAccepted) {
  Rig r;
  uint32_t seq = 1;
  const Bytes args[] = {{},
                        {1},
                        {0x02, 0, 0, 0, 10},
                        {0x00, 0x00, 0x01, 0x93, 0x00, 0x00, 0x00, 0x00},  // ~2024-11
                        {2},
                        {},
                        {},
                        // downlink_start: every type, every sequence and time
                        {0xFF, 0xFE, 0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF},
                        // set_range_calibration: petrie, a = 1 + 1e-6, b = -42 mm, sigmas 1e-7 and 500 mm
                        {0x3B, 0, 0, 0x03, 0xE8, 0xFF, 0xFF, 0xFF, 0xD6, 0, 0, 0, 100, 0, 0, 0x01, 0xF4}};
  static_assert(sizeof(args) / sizeof(args[0]) == kCommandCount);
  for (size_t i = 0; i < kCommandCount; ++i) {
    const Bytes f = sign(static_cast<uint8_t>(kCommandTable[i].id), seq, args[i]);
    const Verdict v = r.auth.check(f.data(), f.size());
    EXPECT_TRUE(v.accepted) << kCommandTable[i].name << " " << to_string(v.reason);
    EXPECT_EQ(r.seq.last_accepted(), seq);
    seq += 3;  // gaps are allowed: only "greater than" matters
  }
}

// set_range_calibration's bounds: a teammate, a within 1 +- 10 %, b within
// +- 1 km, sigmas no wider; the codec round-trips.
TEST(CommandTable, RangeCalibrationArgumentsAndBounds) {
  using swarmsat::comms::RangeCalibrationArgs;
  RangeCalibrationArgs a{0x3A, -12'000'000, -42'500, 50'000, 300};
  uint8_t b[17];
  swarmsat::comms::encode_range_calibration(a, b);
  // (python3: struct.pack('>BiiII', 0x3A, -12000000, -42500, 50000, 300))
  EXPECT_EQ(Bytes(b, b + 17), (Bytes{0x3A, 0xFF, 0x48, 0xE5, 0x00, 0xFF, 0xFF, 0x59, 0xFC, 0, 0, 0xC3, 0x50, 0, 0,
                                      0x01, 0x2C}));
  const RangeCalibrationArgs d = swarmsat::comms::decode_range_calibration(b);
  EXPECT_EQ(d.peer, 0x3A);
  EXPECT_EQ(d.scale_error_ppb, -12'000'000);
  EXPECT_EQ(d.offset_mm, -42'500);
  EXPECT_EQ(validate_command(0x09, b, 17), ArgCheck::ok);
  EXPECT_EQ(validate_command(0x09, b, 16), ArgCheck::bad_length);
  auto check = [&](RangeCalibrationArgs x) {
    swarmsat::comms::encode_range_calibration(x, b);
    return validate_command(0x09, b, 17);
  };
  RangeCalibrationArgs x = a;
  x.peer = 0;
  EXPECT_EQ(check(x), ArgCheck::out_of_bounds);
  x = a;
  x.peer = 0xFF;
  EXPECT_EQ(check(x), ArgCheck::out_of_bounds);
  x = a;
  x.scale_error_ppb = 100'000'001;
  EXPECT_EQ(check(x), ArgCheck::out_of_bounds);
  x = a;
  x.offset_mm = -1'000'001;
  EXPECT_EQ(check(x), ArgCheck::out_of_bounds);
  x = a;
  x.sigma_offset_mm = 1'000'001;
  EXPECT_EQ(check(x), ArgCheck::out_of_bounds);
  x = a;
  x.scale_error_ppb = -100'000'000;
  x.offset_mm = 1'000'000;
  EXPECT_EQ(check(x), ArgCheck::ok);  // the bounds are inclusive
}

// ---------------------------------------------------------- sequence store

TEST(SequenceStore, CodecGoldenAndRejections) {
  uint8_t b[kSequenceRecordSize];
  encode_sequence_record(0x0A0B0C0D, b);
  const uint32_t crc = hal::crc32(b, 12);
  const Bytes want = {0x53, 0x57, 0x53, 0x51, 0x01, 0x00, 0x00, 0x00, 0x0D, 0x0C, 0x0B, 0x0A,
                      uint8_t(crc), uint8_t(crc >> 8), uint8_t(crc >> 16), uint8_t(crc >> 24)};
  EXPECT_EQ(Bytes(b, b + 16), want);
  uint32_t v = 0;
  ASSERT_TRUE(decode_sequence_record(b, v));
  EXPECT_EQ(v, 0x0A0B0C0Du);
  for (size_t bit = 0; bit < kSequenceRecordSize * 8; ++bit) {
    uint8_t c[kSequenceRecordSize];
    std::copy(b, b + 16, c);
    c[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_FALSE(decode_sequence_record(c, v)) << bit;
  }
  uint8_t ff[kSequenceRecordSize];
  std::fill(ff, ff + 16, 0xFF);
  EXPECT_FALSE(decode_sequence_record(ff, v));
}

TEST(SequenceStore, AlternatesCopiesAndLoadsTheLargest) {
  FakeStorage st(kGeo);
  SequenceStore s(st, 0);
  EXPECT_EQ(s.persist(1), Status::invalid_argument);  // not loaded yet
  EXPECT_EQ(s.load(), Status::no_device);
  EXPECT_TRUE(s.ready());
  EXPECT_EQ(s.last_accepted(), 0u);
  EXPECT_EQ(s.persist(0), Status::invalid_argument);
  ASSERT_EQ(s.persist(3), Status::ok);
  ASSERT_EQ(s.persist(9), Status::ok);
  uint32_t v0 = 0, v1 = 0;
  ASSERT_TRUE(decode_sequence_record(&st.mem[0], v0));
  ASSERT_TRUE(decode_sequence_record(&st.mem[kGeo.erase_size], v1));
  EXPECT_EQ(v0, 3u);
  EXPECT_EQ(v1, 9u);
  EXPECT_EQ(s.persist(9), Status::invalid_argument);
  EXPECT_EQ(s.persist(4), Status::invalid_argument);
  ASSERT_EQ(s.persist(10), Status::ok);  // over the older copy (slot 0)
  ASSERT_TRUE(decode_sequence_record(&st.mem[0], v0));
  EXPECT_EQ(v0, 10u);
  SequenceStore fresh(st, 0);
  ASSERT_EQ(fresh.load(), Status::ok);
  EXPECT_EQ(fresh.last_accepted(), 10u);
  ASSERT_EQ(fresh.persist(11), Status::ok);  // goes over slot 1 (9), keeps 10
  ASSERT_TRUE(decode_sequence_record(&st.mem[0], v0));
  EXPECT_EQ(v0, 10u);
}

TEST(SequenceStore, CorruptCopyFallsBackToTheOther) {
  FakeStorage st(kGeo);
  SequenceStore s(st, 0);
  (void)s.load();
  ASSERT_EQ(s.persist(20), Status::ok);
  ASSERT_EQ(s.persist(21), Status::ok);
  st.mem[kGeo.erase_size + 8] ^= 0x40;
  SequenceStore fresh(st, 0);
  ASSERT_EQ(fresh.load(), Status::ok);
  EXPECT_EQ(fresh.last_accepted(), 20u);
}

TEST(SequenceStore, RefusesARegionThatCannotHoldTwoCopies) {
  FakeStorage one({8192, 512, 8192});
  SequenceStore a(one, 0);
  (void)a.load();
  EXPECT_EQ(a.persist(1), Status::invalid_argument);
  FakeStorage st(kGeo);
  SequenceStore b(st, 512);
  (void)b.load();
  EXPECT_EQ(b.persist(1), Status::invalid_argument);
  EXPECT_EQ(st.erases, 0u);
}

// ------------------------------------------------------- power-cut injection

using swarmsat::test::NorStorage;

// For every n in [0, one persist's work]: accept 5 then 9, cut the power
// after n bytes of accepting 12, restore it, reboot. The sequence must be 9
// or 12, never lost or anything else; if it is 12 the frame is a replay now,
// if 9 it is accepted once more.
void sweep(const NorGeometry& g, uint64_t seed) {
  const uint64_t total = g.erase_size + kSequenceRecordSize;
  int saw_old = 0, saw_new = 0;
  for (uint64_t n = 0; n <= total; ++n) {
    SCOPED_TRACE(testing::Message() << "seed " << seed << " cut after " << n << " of " << total);
    NorFlashArray flash(g, seed * 7919u + n);
    NorStorage st(flash);
    SequenceStore seq(st, 0);
    ASSERT_EQ(seq.load(), Status::no_device);
    CommandAuthenticator auth(kKey, seq, kSat);
    ASSERT_TRUE(auth.check(ping(5).data(), ping(5).size()).accepted);
    ASSERT_TRUE(auth.check(ping(9).data(), ping(9).size()).accepted);

    flash.arm_power_cut(n);
    const Verdict v = auth.check(ping(12).data(), ping(12).size());
    EXPECT_EQ(v.accepted, n >= total);
    if (!v.accepted) {
      EXPECT_EQ(v.reason, Reject::storage_error);
      EXPECT_EQ(seq.last_accepted(), 9u);
    }
    flash.restore_power();

    SequenceStore rebooted(st, 0);
    ASSERT_EQ(rebooted.load(), Status::ok) << "the sequence was lost";
    const uint32_t last = rebooted.last_accepted();
    EXPECT_TRUE(last == 9u || last == 12u) << last;
    if (n >= total) {
      EXPECT_EQ(last, 12u);
    }
    CommandAuthenticator auth2(kKey, rebooted, kSat);
    const Verdict again = auth2.check(ping(12).data(), ping(12).size());
    if (last == 12u) {
      ++saw_new;
      EXPECT_FALSE(again.accepted);
      EXPECT_EQ(again.reason, Reject::replay);
    } else {
      ++saw_old;
      EXPECT_TRUE(again.accepted);
    }
    EXPECT_EQ(auth2.check(ping(9).data(), ping(9).size()).reason, Reject::replay);
  }
  EXPECT_GE(saw_old, 1);
  EXPECT_GE(saw_new, 1);
}

TEST(SequenceStorePowerCut, EveryByteOfAPersistSmallSectors) {
  for (uint64_t seed = 1; seed <= 4; ++seed) sweep(NorGeometry{1024, 64, 256}, seed);
}

TEST(SequenceStorePowerCut, EveryByteOfAPersistOnTheSimulatorsNvmGeometry) {
  sweep(NorGeometry{}, 3);
}

}  // namespace
