// The flight log's acceptance (issue 5 item 4): nothing committed is lost to
// a power cut. The whole stack (LogStore -> SpiNor driver -> SpiNorModel)
// is cut at every byte of one append's flash work: the record's page
// program(s), and for an append that opens a sector, every byte of the
// erase-ahead's sector erase and of the new sector header too; in the
// prefix mode (bytes in order, one half-written) and the scatter mode
// (every bit of the operation undefined). After each cut the node reboots
// (new driver and store, fresh RAM) and mounts; then:
//  - every record whose append returned ok is there, intact, except those
//    in the sector the erase-ahead was recycling (retention: the oldest);
//  - the interrupted record is there only if every byte of it reached the
//    flash, and then intact; nothing else appears;
//  - mount read a bounded number of times (simulated operations, not time);
//  - appends continue, never program over anything that is not erased, and
//    survive the next reboot.
// Plus a long campaign of cuts at random simulated times.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "firmware/log/log_store.hpp"
#include "port_host/sim/devices/spi_nor_model.hpp"
#include "support/fake_hal.hpp"
#include "support/spi_nor_bench.hpp"

namespace {

namespace fl = swarmsat::flight_log;
using fl::LogCursor;
using fl::LogRecord;
using fl::LogStore;
using fl::MountMode;
using hal::Status;
using swarmsat::drivers::SpiNor;
using swarmsat::sim::SpiNorCutMode;
using swarmsat::sim::SpiNorImage;
using swarmsat::sim::SpiNorModel;
using swarmsat::sim::SpiNorModelConfig;
using swarmsat::test::FakeClock;
using Bytes = std::vector<uint8_t>;

constexpr uint32_t kFlashSize = 64 * 1024;  // 16 sectors
constexpr uint32_t kSector = 4096;

using ModelSpi = swarmsat::test::NorModelSpi;

SpiNorModelConfig model_cfg(uint64_t seed = 1) {
  SpiNorModelConfig c;
  c.size = kFlashSize;
  c.seed = seed;
  return c;
}

struct Flash {
  explicit Flash(uint64_t seed = 1) : model(model_cfg(seed)), spi(model, clock) {}
  Flash(const SpiNorImage& img, uint64_t seed) : Flash(seed) { EXPECT_TRUE(model.restore(img)); }
  FakeClock clock;
  SpiNorModel model;
  ModelSpi spi;
};

struct Node {
  explicit Node(Flash& f) : nor(f.spi), log(nor) {}
  Status boot(MountMode m = MountMode::fresh_sector) {
    const Status s = nor.init();
    return s == Status::ok ? log.mount(m) : s;
  }
  SpiNor nor;
  LogStore log;
};

struct Rec {
  uint32_t seq = 0;
  uint8_t type = 0;
  uint64_t ts = 0;
  Bytes payload;
  bool operator==(const Rec&) const = default;
};

Rec make(uint32_t i, size_t len) {
  Rec r;
  r.type = static_cast<uint8_t>(1 + i % 6);
  r.ts = 5000000 + 1000ull * i;
  r.payload.resize(len);
  for (size_t k = 0; k < len; ++k) r.payload[k] = static_cast<uint8_t>(0x5A ^ (i * 11 + k * 3));
  return r;
}

bool append(LogStore& log, Rec& r) {
  const auto s = log.append(r.type, r.ts, r.payload.data(), r.payload.size());
  if (s.ok()) r.seq = s.value();
  return s.ok();
}

std::vector<Rec> read_all(LogStore& log) {
  LogCursor c;
  LogRecord r;
  std::vector<Rec> v;
  for (;;) {
    const auto x = log.next(c, r, 0);
    EXPECT_TRUE(x.ok()) << hal::to_string(x.status());
    if (!x.ok() || !x.value()) break;
    v.push_back(Rec{r.header.seq, r.header.type, r.header.timestamp_ms, Bytes(r.payload, r.payload + r.header.length)});
  }
  return v;
}

Bytes encoded(const Rec& r) {
  Bytes out(fl::kMaxRecordSize);
  out.resize(fl::encode_record(r.type, r.seq, r.ts, r.payload.data(), r.payload.size(), out.data(), out.size()));
  return out;
}

// The seqs of the valid records of one sector in an image (the chain from
// its first record).
std::set<uint32_t> records_in_sector(const SpiNorImage& img, uint32_t sector) {
  std::set<uint32_t> seqs;
  uint32_t off = fl::kSectorHeaderSize;
  const uint8_t* base = img.cells.data() + sector * kSector;
  fl::RecordHeader h;
  while (off < kSector && fl::decode_record(base + off, kSector - off, h, nullptr)) {
    seqs.insert(h.seq);
    off += static_cast<uint32_t>(h.size());
  }
  return seqs;
}

// A mount's reads: N headers, <= N more, index groups and sectors walked
// back (two reads each, a few sectors without records on top here), one
// sector's records.
uint64_t mount_read_bound() { return 2 * 16 + 1 + 2 * (16 + 4) + 2 * (kSector / 16) + 1; }

// The state before the append under test.
struct Before {
  SpiNorImage image;
  std::vector<Rec> present;  // what the log holds
  uint32_t next_index = 0;   // make() index of the next record
};

// Fills the write sector so that a record of `len` bytes of payload fits
// (opens no sector) or does not (opens one), starting from `img`.
Before arrange(const SpiNorImage* img, uint32_t first_index, uint32_t records, size_t filler_len,
               bool crossing, size_t in_flight_len) {
  Flash f(img ? *img : Flash().model.image(), 1);
  Node n(f);
  EXPECT_EQ(n.boot(MountMode::resume_if_clean), Status::ok);  // no cut since: continue in place
  Before b;
  uint32_t i = first_index;
  for (uint32_t k = 0; k < records; ++k, ++i) {
    Rec r = make(i, filler_len);
    EXPECT_TRUE(append(n.log, r));
  }
  const uint32_t need = static_cast<uint32_t>(fl::kRecordHeaderSize + in_flight_len);
  if (crossing) {
    while (n.log.write_room() >= need) {
      const uint32_t room = n.log.write_room();
      const size_t len = room - need >= fl::kRecordHeaderSize + filler_len
                             ? filler_len
                             : (room - need + 1 > fl::kRecordHeaderSize ? room - need + 1 - fl::kRecordHeaderSize : 0);
      Rec r = make(i++, len);
      EXPECT_TRUE(append(n.log, r));
    }
  } else {
    EXPECT_GE(n.log.write_room(), need);
  }
  b.present = read_all(n.log);
  b.image = f.model.image();
  b.next_index = i;
  return b;
}

struct SweepStats {
  uint32_t runs = 0;
  uint32_t in_flight_present = 0;
  uint32_t recycled_losses = 0;  // runs where records of the recycled sector went
};

// Cuts the append of `in_flight` (made on top of `before`) at every work byte
// that `take` accepts, in `mode`, and checks the recovery.
// (void, so that ASSERT_* can stop it; the stats come back through `st`.)
void sweep_into(SweepStats& st, const Before& before, Rec in_flight, SpiNorCutMode mode, MountMode recovery,
                const std::function<bool(uint64_t, uint64_t)>& take) {
  // A reference run without a cut: how much work the append is, where the
  // record lands, and which sector (if any) it recycles.
  uint64_t work = 0;
  uint32_t rec_addr = 0;
  std::set<uint32_t> recycled;
  uint64_t erase_work = 0;
  {
    Flash f(before.image, 1);
    Node n(f);
    EXPECT_EQ(n.boot(MountMode::resume_if_clean), Status::ok);
    const uint64_t w0 = f.model.work_bytes();
    const std::vector<uint32_t> wear0 = f.model.sector_erases();
    Rec r = in_flight;
    EXPECT_TRUE(append(n.log, r));
    work = f.model.work_bytes() - w0;
    in_flight.seq = r.seq;
    for (uint32_t s = 0; s < wear0.size(); ++s)
      if (f.model.sector_erases()[s] != wear0[s]) {
        recycled = records_in_sector(before.image, s);
        erase_work = kSector;
      }
    const Bytes bytes = encoded(in_flight);
    const auto it = std::search(f.model.cells().begin(), f.model.cells().end(), bytes.begin(), bytes.end());
    EXPECT_NE(it, f.model.cells().end());
    rec_addr = static_cast<uint32_t>(it - f.model.cells().begin());
  }
  const Bytes want_bytes = encoded(in_flight);
  std::map<uint32_t, const Rec*> committed;
  for (const Rec& p : before.present) committed[p.seq] = &p;
  EXPECT_EQ(work, erase_work + (erase_work ? fl::kSectorHeaderSize : 0) + want_bytes.size());

  for (uint64_t cut = 0; cut < work; ++cut) {
    if (!take(cut, erase_work)) continue;
    ++st.runs;
    Flash f(before.image, 1000 + cut);
    {
      Node n(f);
      ASSERT_EQ(n.boot(MountMode::resume_if_clean), Status::ok);
      f.model.arm_power_cut(cut, mode);
      Rec r = in_flight;
      EXPECT_FALSE(append(n.log, r)) << "cut " << cut << ": ok before the record was on flash";
      ASSERT_TRUE(f.model.power_lost(f.clock.now_us())) << cut;
    }
    f.clock.advance(1000000);
    f.model.power_on(f.clock.now_us());
    const uint64_t erases_before_mount = f.model.counters().sector_erases;
    auto n = std::make_unique<Node>(f);
    ASSERT_EQ(n->boot(recovery), Status::ok) << cut;
    EXPECT_EQ(f.model.counters().sector_erases, erases_before_mount);  // mount writes nothing
    EXPECT_LE(n->log.mount_report().storage_reads, mount_read_bound()) << cut;

    const std::vector<Rec> got = read_all(n->log);
    const bool intact = std::equal(want_bytes.begin(), want_bytes.end(), f.model.cells().begin() + rec_addr);
    bool in_flight_seen = false;
    for (size_t i = 0; i < got.size(); ++i) {
      if (i > 0) {
        EXPECT_LT(got[i - 1].seq, got[i].seq) << cut;
      }
      if (got[i].seq == in_flight.seq) {
        in_flight_seen = true;
        EXPECT_EQ(got[i], in_flight) << cut;
        continue;
      }
      const auto it = committed.find(got[i].seq);
      ASSERT_NE(it, committed.end()) << "cut " << cut << ": a record that was never committed, seq " << got[i].seq;
      EXPECT_EQ(got[i], *it->second) << cut;
    }
    EXPECT_EQ(in_flight_seen, intact) << "cut " << cut;
    st.in_flight_present += in_flight_seen;
    bool lost_recycled = false;
    std::set<uint32_t> got_seqs;
    for (const Rec& g : got) got_seqs.insert(g.seq);
    for (const Rec& p : before.present) {
      const bool there = got_seqs.count(p.seq) != 0;
      if (recycled.count(p.seq)) {
        lost_recycled = lost_recycled || !there;
        continue;
      }
      EXPECT_TRUE(there) << "cut " << cut << ": committed record " << p.seq << " lost";
    }
    st.recycled_losses += lost_recycled;

    // Appends continue, into erased flash only, and survive a reboot.
    const uint64_t over0 = f.model.counters().programs_over_unerased;
    std::vector<Rec> more;
    for (uint32_t k = 0; k < 3; ++k) {
      Rec r = make(before.next_index + 1 + k, 60 + 40 * k);
      ASSERT_TRUE(append(n->log, r)) << cut;
      EXPECT_GT(r.seq, got.empty() ? 0u : got.back().seq);
      more.push_back(r);
    }
    EXPECT_EQ(f.model.counters().programs_over_unerased, over0) << cut;
    n = std::make_unique<Node>(f);
    ASSERT_EQ(n->boot(), Status::ok);
    const std::vector<Rec> again = read_all(n->log);
    ASSERT_GE(again.size(), 3u) << cut;
    EXPECT_TRUE(std::equal(more.begin(), more.end(), again.end() - 3)) << cut;
    // The older part is what the log held after the cut, minus its oldest
    // records if the next sector's preparation recycled some.
    const size_t old = again.size() - 3;
    ASSERT_LE(old, got.size()) << cut;
    EXPECT_TRUE(std::equal(again.begin(), again.begin() + static_cast<long>(old), got.end() - static_cast<long>(old)))
        << cut;
  }
}

SweepStats sweep(const Before& before, const Rec& in_flight, SpiNorCutMode mode, MountMode recovery,
                 const std::function<bool(uint64_t, uint64_t)>& take) {
  SweepStats st;
  sweep_into(st, before, in_flight, mode, recovery, take);
  return st;
}

bool every_byte(uint64_t, uint64_t) { return true; }

// ---------------------------------------------------------------- the sweeps

TEST(LogPowerCut, EveryByteOfAProgramInsideOnePage) {
  const Before b = arrange(nullptr, 0, 5, 84, false, 150);  // the record at 516..682, in page 2
  for (SpiNorCutMode mode : {SpiNorCutMode::prefix, SpiNorCutMode::scatter}) {
    const SweepStats st = sweep(b, make(b.next_index, 150), mode, MountMode::fresh_sector, every_byte);
    EXPECT_EQ(st.runs, 166u);
    // Cut at its last byte, the record can still be complete by chance; earlier, never.
    EXPECT_LE(st.in_flight_present, 1u);
  }
}

TEST(LogPowerCut, EveryByteOfAProgramAcrossTwoPages) {
  const Before b = arrange(nullptr, 0, 10, 84, false, 150);  // the record at 1016..1182: pages 3 and 4
  for (SpiNorCutMode mode : {SpiNorCutMode::prefix, SpiNorCutMode::scatter})
    EXPECT_EQ(sweep(b, make(b.next_index, 150), mode, MountMode::fresh_sector, every_byte).runs, 166u);
}

TEST(LogPowerCut, EveryByteOfAProgramThenAResumingMount) {
  // resume_if_clean after a cut must see the torn bytes and not resume over them.
  const Before b = arrange(nullptr, 0, 5, 84, false, 150);
  for (SpiNorCutMode mode : {SpiNorCutMode::prefix, SpiNorCutMode::scatter})
    sweep(b, make(b.next_index, 150), mode, MountMode::resume_if_clean, every_byte);
}

TEST(LogPowerCut, EveryStepOfOpeningASectorWhileTheRingFills) {
  // The append opens sector 1: erase-ahead of sector 2 (blank), its header,
  // then the record at the start of sector 1.
  const Before b = arrange(nullptr, 0, 30, 84, true, 150);
  const SweepStats prefix = sweep(b, make(b.next_index, 150), SpiNorCutMode::prefix, MountMode::fresh_sector, every_byte);
  EXPECT_EQ(prefix.runs, 4096u + 16 + 166);
  const auto some = [](uint64_t cut, uint64_t erase) { return cut >= erase || cut % 17 == 0 || cut + 3 >= erase; };
  sweep(b, make(b.next_index, 150), SpiNorCutMode::scatter, MountMode::fresh_sector, some);
}

TEST(LogPowerCut, EveryStepOfOpeningASectorThatRecyclesTheOldest) {
  // A full ring (wrapped twice): the erase-ahead erases the tail sector,
  // whose records are the only ones allowed to go.
  Before full = arrange(nullptr, 0, 700, 200, false, 0);  // ~2.3 laps of 216-byte records
  full = arrange(&full.image, full.next_index, 0, 200, true, 150);
  ASSERT_GT(full.present.front().seq, 100u);  // it has wrapped
  const SweepStats prefix =
      sweep(full, make(full.next_index, 150), SpiNorCutMode::prefix, MountMode::fresh_sector, every_byte);
  EXPECT_EQ(prefix.runs, 4096u + 16 + 166);
  EXPECT_GT(prefix.recycled_losses, 4000u);  // from the erase's first bytes on, the tail is gone
  const auto some = [](uint64_t cut, uint64_t erase) { return cut >= erase || cut % 13 == 0 || cut < 8; };
  const SweepStats scatter = sweep(full, make(full.next_index, 150), SpiNorCutMode::scatter, MountMode::fresh_sector, some);
  EXPECT_GT(scatter.runs, 400u);
}

TEST(LogPowerCut, EveryStepOfTheFirstAppendAfterARecovery) {
  // After a fresh-sector mount the first append opens the spare: the same
  // phases again, from a state a previous cut left (a torn record).
  Before b = arrange(nullptr, 0, 8, 84, false, 150);
  {
    Flash f(b.image, 7);
    Node n(f);
    ASSERT_EQ(n.boot(MountMode::resume_if_clean), Status::ok);
    f.model.arm_power_cut(60);  // 60 bytes into the record: its header and part of its payload
    Rec r = make(b.next_index, 150);
    EXPECT_FALSE(append(n.log, r));
    EXPECT_EQ(f.model.counters().sector_erases, 0u);  // in place: no sector opened
    f.model.power_on(f.clock.now_us());
    b.image = f.model.image();
  }
  {
    Flash f(b.image, 8);
    Node n(f);
    ASSERT_EQ(n.boot(MountMode::resume_if_clean), Status::ok);
    EXPECT_TRUE(n.log.mount_report().torn_after_head);
    EXPECT_FALSE(n.log.mount_report().resumed);
  }
  const SweepStats st =
      sweep(b, make(b.next_index + 1, 120), SpiNorCutMode::prefix, MountMode::fresh_sector, every_byte);
  EXPECT_EQ(st.runs, 4096u + 16 + 136);
}

TEST(LogPowerCut, EveryStepOfTheFirstFormat) {
  Flash blank;
  const SpiNorImage img = blank.model.image();
  // Format work: one sector erase and a 16-byte header.
  for (uint64_t cut = 0; cut < 4096 + 16; cut += (cut < 4090 ? 9 : 1)) {
    Flash f(img, cut);
    {
      Node n(f);
      f.model.arm_power_cut(cut);
      EXPECT_NE(n.boot(), Status::ok) << cut;
    }
    f.model.power_on(f.clock.now_us());
    Node n(f);
    ASSERT_EQ(n.boot(), Status::ok) << cut;
    Rec r = make(1, 40);
    ASSERT_TRUE(append(n.log, r)) << cut;
    Node again(f);
    ASSERT_EQ(again.boot(), Status::ok);
    const std::vector<Rec> got = read_all(again.log);
    ASSERT_EQ(got.size(), 1u) << cut;
    EXPECT_EQ(got[0], r);
  }
}

// ---------------------------------------------------------------- a campaign

// Bursts of appends cut at random simulated times, reboots in between, for
// a long time over a wrapping ring: after every reboot the log is exactly
// the newest committed records (no holes), plus at most the interrupted one.
TEST(LogPowerCut, RandomTimedCutsOverManyWraps) {
  Flash f(42);
  std::vector<Rec> acked;
  uint64_t rng = 0x2545F4914F6CDD1Dull;
  const auto rand = [&](uint64_t n) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng % n;
  };
  uint32_t index = 0, cuts = 0, clean_reboots = 0, resumed = 0;
  bool prev_cut = true;
  std::vector<size_t> burst_start;  // acked.size() when each round's burst began
  for (int round = 0; round < 400; ++round) {
    Node n(f);
    // After a power loss the log continues in a new sector; after a reset
    // with the flash powered it may continue in place.
    ASSERT_EQ(n.boot(prev_cut ? MountMode::fresh_sector : MountMode::resume_if_clean), Status::ok);
    resumed += n.log.mount_report().resumed;
    const std::vector<Rec> got = read_all(n.log);
    // The newest committed records, contiguous and intact; the interrupted
    // one may follow them.
    const size_t committed = acked.size();
    size_t k = 0;
    while (k < got.size() && committed > 0 && got[k].seq <= acked.back().seq) ++k;
    ASSERT_LE(got.size() - k, 1u) << round;
    ASSERT_LE(k, committed) << round;
    for (size_t i = 0; i < k; ++i) ASSERT_EQ(got[i], acked[committed - k + i]) << round << " " << i;
    // Retention: at least everything of the last two rounds (< 10 sectors).
    if (round >= 2) {
      ASSERT_GE(k, committed - burst_start[round - 2]) << round;
    }
    if (got.size() > k) acked.push_back(got.back());  // it reached the flash whole: committed now
    const bool cut = rand(4) != 0;
    if (cut) {
      f.model.cut_power_at(f.clock.now_us() + 1 + rand(120000), rand(2) ? SpiNorCutMode::scatter : SpiNorCutMode::prefix);
      ++cuts;
    } else {
      ++clean_reboots;
    }
    burst_start.push_back(acked.size());
    const uint32_t burst = 1 + static_cast<uint32_t>(rand(60));
    for (uint32_t b = 0; b < burst; ++b) {
      Rec r = make(index++, rand(fl::kMaxPayload + 1));
      if (!append(n.log, r)) break;
      acked.push_back(r);
    }
    prev_cut = cut;
    f.clock.advance(1000000);
    f.model.power_on(f.clock.now_us());
  }
  EXPECT_GT(cuts, 250u);
  EXPECT_GT(clean_reboots, 50u);
  EXPECT_GT(resumed, 20u);
  EXPECT_GT(acked.size(), 3000u);
  EXPECT_EQ(f.model.counters().programs_over_unerased, 0u);
  const std::vector<uint32_t>& wear = f.model.sector_erases();
  const auto [lo, hi] = std::minmax_element(wear.begin(), wear.end());
  EXPECT_GE(*lo, 10u);
  // Sequential use: even, but for erase-aheads that were cut and redone.
  EXPECT_LE(*hi - *lo, 1u + f.model.counters().interrupted);
}

}  // namespace
