// firmware/log/log_store: the flight log over the real SPI NOR driver and
// the simulator's W25Q128JV model (small geometries for speed): append and
// read back, filters, wrap-around over the whole device, seeks through the
// RAM index, wear spread, mount cost, failures that abandon a sector, and
// the log over a plain hal::Storage. Power cuts: test_log_power_cut.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "firmware/log/log_store.hpp"
#include "port_host/sim/devices/spi_nor_model.hpp"
#include "support/fake_hal.hpp"
#include "support/spi_nor_bench.hpp"

namespace {

namespace fl = swarmsat::flight_log;
using fl::LogConfig;
using fl::LogCursor;
using fl::LogFilter;
using fl::LogRecord;
using fl::LogStore;
using fl::MountMode;
using fl::RecordType;
using hal::Status;
using swarmsat::drivers::SpiNor;
using swarmsat::sim::SpiNorModel;
using swarmsat::sim::SpiNorModelConfig;
using swarmsat::test::FakeClock;
using swarmsat::test::FakeStorage;
using Bytes = std::vector<uint8_t>;

using ModelSpi = swarmsat::test::NorModelSpi;

// The flash and its bus outlive the node: a reboot builds a new driver and
// store (fresh RAM) over the same model.
struct Flash {
  explicit Flash(uint32_t size = 64 * 1024) : model(cfg(size)), spi(model, clock) {}
  static SpiNorModelConfig cfg(uint32_t size) {
    SpiNorModelConfig c;
    c.size = size;
    return c;
  }
  FakeClock clock;
  SpiNorModel model;
  ModelSpi spi;
};

struct Node {
  explicit Node(Flash& f, const LogConfig& c = {}) : nor(f.spi), log(nor, c) {}
  Status boot(MountMode m = MountMode::fresh_sector) {
    const Status s = nor.init();
    return s == Status::ok ? log.mount(m) : s;
  }
  SpiNor nor;
  LogStore log;
};

struct Rec {
  uint32_t seq;
  uint8_t type;
  uint64_t ts;
  Bytes payload;
  bool operator==(const Rec&) const = default;
};

// The i-th test record: types cycle through 1..6, lengths 0..200, time 250 ms apart.
Rec make(uint32_t i) {
  Rec r;
  r.seq = 0;
  r.type = static_cast<uint8_t>(1 + i % 6);
  r.ts = 1000000 + 250ull * i;
  r.payload.resize((i * 37) % (fl::kMaxPayload + 1));
  for (size_t k = 0; k < r.payload.size(); ++k) r.payload[k] = static_cast<uint8_t>(i * 13 + k * 7);
  return r;
}

// Appends make(i) for i in [from, to); returns the committed records.
std::vector<Rec> fill(LogStore& log, uint32_t from, uint32_t to, size_t max_len = fl::kMaxPayload) {
  std::vector<Rec> out;
  for (uint32_t i = from; i < to; ++i) {
    Rec r = make(i);
    if (r.payload.size() > max_len) r.payload.resize(max_len);
    const auto seq = log.append(r.type, r.ts, r.payload.data(), r.payload.size());
    EXPECT_TRUE(seq.ok()) << i << " " << hal::to_string(seq.status());
    if (!seq.ok()) break;
    r.seq = seq.value();
    out.push_back(r);
  }
  return out;
}

std::vector<Rec> read_all(LogStore& log, const LogFilter& f = {}) {
  LogCursor c(f);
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

// ------------------------------------------------------------------ basics

TEST(LogStore, ABlankDeviceIsFormattedOnFirstMount) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  EXPECT_TRUE(n.log.mount_report().formatted);
  EXPECT_EQ(n.log.ring_sectors(), 1u);
  EXPECT_FALSE(n.log.has_records());
  EXPECT_EQ(n.log.next_seq(), 1u);
  EXPECT_TRUE(read_all(n.log).empty());
  EXPECT_EQ(f.model.sector_erases()[0], 1u);
  // Without format_if_blank a blank region is reported, and nothing written.
  Flash g;
  LogConfig c;
  c.format_if_blank = false;
  Node m(g, c);
  EXPECT_EQ(m.boot(), Status::no_device);
  EXPECT_EQ(g.model.counters().sector_erases, 0u);
}

TEST(LogStore, AppendsReadBackInOrderWithTheirContent) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  const std::vector<Rec> want = fill(n.log, 0, 60);
  ASSERT_EQ(want.size(), 60u);
  EXPECT_EQ(want.front().seq, 1u);
  EXPECT_EQ(want.back().seq, 60u);
  EXPECT_EQ(read_all(n.log), want);
  EXPECT_EQ(n.log.last_seq(), 60u);
  EXPECT_EQ(n.log.last_timestamp_ms(), want.back().ts);
  EXPECT_EQ(n.log.counters().appends, 60u);
  EXPECT_EQ(f.model.counters().programs_over_unerased, 0u);
}

TEST(LogStore, ACursorAtTheEndPicksUpLaterAppends) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  LogCursor c;
  LogRecord r;
  auto x = n.log.next(c, r);
  ASSERT_TRUE(x.ok());
  EXPECT_FALSE(x.value());
  std::vector<uint32_t> seen;
  for (uint32_t round = 0; round < 40; ++round) {  // across several sector changes
    fill(n.log, round * 5, round * 5 + 5);
    for (;;) {
      x = n.log.next(c, r);
      ASSERT_TRUE(x.ok());
      if (!x.value()) break;
      seen.push_back(r.header.seq);
    }
    EXPECT_FALSE(c.done());
  }
  ASSERT_EQ(seen.size(), 200u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i + 1);
}

TEST(LogStore, FiltersByTypeSequenceAndTime) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  const std::vector<Rec> all = fill(n.log, 0, 120);
  LogFilter by_type;
  by_type.types = fl::type_bit(RecordType::event) | fl::type_bit(RecordType::power_sample);
  std::vector<Rec> want;
  for (const Rec& r : all)
    if (r.type == 5 || r.type == 6) want.push_back(r);
  EXPECT_EQ(read_all(n.log, by_type), want);

  LogFilter by_seq;
  by_seq.seq_min = 17;
  by_seq.seq_max = 42;
  const std::vector<Rec> s = read_all(n.log, by_seq);
  ASSERT_EQ(s.size(), 26u);
  EXPECT_EQ(s.front(), all[16]);
  EXPECT_EQ(s.back(), all[41]);

  LogFilter by_time;
  by_time.t_min_ms = all[70].ts - 1;  // between two records
  by_time.t_max_ms = all[90].ts;
  const std::vector<Rec> t = read_all(n.log, by_time);
  ASSERT_EQ(t.size(), 21u);
  EXPECT_EQ(t.front(), all[70]);
  EXPECT_EQ(t.back(), all[90]);

  LogFilter combined = by_seq;
  combined.types = fl::type_bit(RecordType::gps_fix);
  for (const Rec& r : read_all(n.log, combined)) {
    EXPECT_EQ(r.type, 1);
    EXPECT_GE(r.seq, 17u);
    EXPECT_LE(r.seq, 42u);
  }
}

TEST(LogStore, AppendRefusesWhatTheFormatCannotHold) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  const Bytes big(fl::kMaxPayload + 1, 1);
  EXPECT_EQ(n.log.append(uint8_t{0}, 0, nullptr, 0).status(), Status::invalid_argument);
  EXPECT_EQ(n.log.append(uint8_t{16}, 0, nullptr, 0).status(), Status::invalid_argument);
  EXPECT_EQ(n.log.append(RecordType::event, 0, big.data(), big.size()).status(), Status::invalid_argument);
  EXPECT_EQ(n.log.append(RecordType::event, fl::kMaxTimestampMs + 1, nullptr, 0).status(), Status::invalid_argument);
  EXPECT_EQ(n.log.counters().rejected, 4u);
  EXPECT_EQ(n.log.next_seq(), 1u);  // nothing consumed
  EXPECT_EQ(n.log.append(RecordType::event, 5, nullptr, 0).value(), 1u);
  LogStore unmounted(n.nor);
  EXPECT_EQ(unmounted.append(RecordType::event, 5, nullptr, 0).status(), Status::no_device);
}

// ------------------------------------------------------------------ reboots

TEST(LogStore, RemountFindsEveryRecordAndContinuesTheSequence) {
  Flash f;
  std::vector<Rec> want;
  {
    Node n(f);
    ASSERT_EQ(n.boot(), Status::ok);
    want = fill(n.log, 0, 45);
  }
  auto n = std::make_unique<Node>(f);
  ASSERT_EQ(n->boot(), Status::ok);
  EXPECT_FALSE(n->log.mount_report().formatted);
  EXPECT_FALSE(n->log.mount_report().resumed);
  EXPECT_FALSE(n->log.mount_report().torn_after_head);
  EXPECT_EQ(read_all(n->log), want);
  EXPECT_EQ(n->log.next_seq(), 46u);
  const std::vector<Rec> more = fill(n->log, 45, 50);
  want.insert(want.end(), more.begin(), more.end());
  EXPECT_EQ(more.front().seq, 46u);
  n = std::make_unique<Node>(f);
  ASSERT_EQ(n->boot(), Status::ok);
  EXPECT_EQ(read_all(n->log), want);
  EXPECT_EQ(f.model.counters().programs_over_unerased, 0u);
}

TEST(LogStore, FreshMountsStartANewSectorAndCleanResumesDoNot) {
  Flash f;
  {
    Node n(f);
    ASSERT_EQ(n.boot(), Status::ok);
    fill(n.log, 0, 3, 20);
  }
  const uint64_t prepared_before = f.model.counters().sector_erases;
  {
    Node n(f);
    ASSERT_EQ(n.boot(MountMode::resume_if_clean), Status::ok);
    EXPECT_TRUE(n.log.mount_report().resumed);
    fill(n.log, 3, 6, 20);
    EXPECT_EQ(f.model.counters().sector_erases, prepared_before);  // same sector, no erase
  }
  {
    Node n(f);
    ASSERT_EQ(n.boot(MountMode::fresh_sector), Status::ok);
    EXPECT_FALSE(n.log.mount_report().resumed);
    EXPECT_EQ(n.log.counters().sectors_abandoned, 1u);
    fill(n.log, 6, 7, 20);
    EXPECT_EQ(f.model.counters().sector_erases, prepared_before + 1);  // erase-ahead of the next
  }
  // Reboots without appends consume nothing.
  for (int i = 0; i < 5; ++i) {
    Node n(f);
    ASSERT_EQ(n.boot(), Status::ok);
  }
  EXPECT_EQ(f.model.counters().sector_erases, prepared_before + 1);
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  const std::vector<Rec> got = read_all(n.log);
  ASSERT_EQ(got.size(), 7u);
  for (uint32_t i = 0; i < 7; ++i) EXPECT_EQ(got[i].seq, i + 1);
}

// ------------------------------------------------------------------ the ring

TEST(LogStore, WrapsAroundTheWholeDeviceKeepingAContiguousNewestPart) {
  Flash f;  // 64 KiB: 16 sectors
  auto n = std::make_unique<Node>(f);
  ASSERT_EQ(n->boot(), Status::ok);
  std::vector<Rec> all;
  for (uint32_t round = 0; round < 16; ++round) {
    const std::vector<Rec> more = fill(n->log, round * 200, round * 200 + 200);
    all.insert(all.end(), more.begin(), more.end());
    const std::vector<Rec> got = read_all(n->log);
    ASSERT_FALSE(got.empty());
    // What the log holds is exactly the newest records, no holes.
    const size_t first = all.size() - got.size();
    for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], all[first + i]) << round << " " << i;
  }
  EXPECT_GT(n->log.counters().sectors_recycled, 3 * 16u);  // wrapped more than three times
  EXPECT_EQ(n->log.ring_sectors(), 16u);
  // At least 14 sectors of data are always kept (the spare and the erase-ahead margin aside).
  const std::vector<Rec> kept = read_all(n->log);
  size_t bytes = 0;
  for (const Rec& r : kept) bytes += 16 + r.payload.size();
  EXPECT_GT(bytes, 13u * (4096 - 16));
  // A reboot sees the same.
  n = std::make_unique<Node>(f);
  ASSERT_EQ(n->boot(), Status::ok);
  EXPECT_EQ(read_all(n->log), kept);
  EXPECT_EQ(n->log.next_seq(), all.back().seq + 1);
  EXPECT_EQ(f.model.counters().programs_over_unerased, 0u);
}

TEST(LogStore, WearIsSpreadEvenlyOverEverySector) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  for (uint32_t i = 0; n.log.counters().sectors_recycled < 20 * 16; ++i) {
    const Rec r = make(i);
    ASSERT_TRUE(n.log.append(r.type, r.ts, r.payload.data(), r.payload.size()).ok());
  }
  const std::vector<uint32_t>& wear = f.model.sector_erases();
  const auto [lo, hi] = std::minmax_element(wear.begin(), wear.end());
  EXPECT_GE(*lo, 20u);
  EXPECT_LE(*hi - *lo, 1u);
}

TEST(LogStore, WearStaysEvenAcrossReboots) {
  Flash f;
  for (uint32_t boot = 0; boot < 60; ++boot) {
    Node n(f);
    ASSERT_EQ(n.boot(boot % 2 ? MountMode::fresh_sector : MountMode::resume_if_clean), Status::ok);
    fill(n.log, boot * 40, boot * 40 + 40);
  }
  const std::vector<uint32_t>& wear = f.model.sector_erases();
  const auto [lo, hi] = std::minmax_element(wear.begin(), wear.end());
  EXPECT_GE(*lo, 3u);
  EXPECT_LE(*hi - *lo, 1u);
}

TEST(LogStore, ACursorOverrunByTheWriterRestartsAtTheOldest) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  fill(n.log, 0, 100);
  LogCursor c;
  LogRecord r;
  ASSERT_TRUE(n.log.next(c, r).value());
  EXPECT_EQ(r.header.seq, 1u);
  fill(n.log, 100, 1000);  // laps the cursor's sector
  ASSERT_TRUE(n.log.next(c, r).value());
  EXPECT_EQ(c.overruns(), 1u);
  EXPECT_EQ(n.log.counters().cursor_overruns, 1u);
  EXPECT_EQ(r.header.seq, read_all(n.log).front().seq);
}

TEST(LogStore, NextStopsAfterItsScanBudget) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  fill(n.log, 0, 300);
  LogFilter none;
  none.types = fl::type_bit(uint8_t{12});  // no such records
  LogCursor c(none);
  LogRecord r;
  int calls = 0;
  for (;; ++calls) {
    const auto x = n.log.next(c, r, 10);
    if (x.ok()) {
      EXPECT_FALSE(x.value());
      break;
    }
    ASSERT_EQ(x.status(), Status::busy);
    ASSERT_LT(calls, 1000);
  }
  EXPECT_GE(calls, 30);  // 300 records, 10 at a time
}

// ------------------------------------------------------------------ seeks and cost

struct Big {
  explicit Big(uint32_t flash_size, uint32_t records) : f(flash_size), n(f) {
    EXPECT_EQ(n.boot(), Status::ok);
    all = fill(n.log, 0, records, 60);
  }
  Flash f;
  Node n;
  std::vector<Rec> all;
};

TEST(LogStore, SeeksBySequenceAndTimeThroughTheIndexAreCheap) {
  // 4 MiB: 1024 sectors, four per index entry; about half full.
  Big b(4u << 20, 40000);
  EXPECT_EQ(b.n.log.index_span(), 4u);
  const uint32_t sector_records = 4096 / 16;
  for (uint32_t k = 0; k < 40; ++k) {
    const Rec& target = b.all[(k * 7919u) % b.all.size()];
    LogFilter f;
    f.seq_min = target.seq;
    LogCursor c(f);
    LogRecord r;
    const uint64_t r0 = b.n.log.counters().storage_reads;
    ASSERT_TRUE(b.n.log.next(c, r, 0).value());
    EXPECT_EQ(r.header.seq, target.seq);
    // The index entry, a walk of at most two groups of sector headers, and
    // the records of one sector, each two reads (header, payload).
    const uint64_t reads = b.n.log.counters().storage_reads - r0;
    EXPECT_LE(reads, 2 * (2 * 4 + 2) + 2 * sector_records) << k;

    LogFilter t;
    t.t_min_ms = target.ts;
    LogCursor ct(t);
    const uint64_t t0 = b.n.log.counters().storage_reads;
    ASSERT_TRUE(b.n.log.next(ct, r, 0).value());
    EXPECT_EQ(r.header.seq, target.seq);
    EXPECT_LE(b.n.log.counters().storage_reads - t0, 2 * (2 * 4 + 2) + 2 * sector_records) << k;
  }
}

TEST(LogStore, SeeksStayCorrectAfterTheRingWraps) {
  Big b(256 * 1024, 20000);  // 64 sectors, span 1, wrapped several times
  const std::vector<Rec> kept = read_all(b.n.log);
  ASSERT_GT(kept.size(), 1000u);
  ASSERT_GT(kept.front().seq, 1u);
  for (uint32_t k = 0; k < 60; ++k) {
    const size_t i = (k * 104729u) % kept.size();
    LogFilter f;
    f.seq_min = kept[i].seq;
    f.seq_max = kept[i].seq + 2;
    const std::vector<Rec> got = read_all(b.n.log, f);
    ASSERT_FALSE(got.empty());
    EXPECT_EQ(got.front(), kept[i]);
    LogFilter t;
    t.t_min_ms = kept[i].ts;
    t.t_max_ms = kept[i].ts;
    const std::vector<Rec> at = read_all(b.n.log, t);
    ASSERT_EQ(at.size(), 1u);
    EXPECT_EQ(at.front(), kept[i]);
  }
  // Before the oldest: from the oldest. After the newest: nothing.
  LogFilter early;
  early.seq_min = 1;
  EXPECT_EQ(read_all(b.n.log, early).front(), kept.front());
  LogFilter late;
  late.seq_min = kept.back().seq + 1;
  EXPECT_TRUE(read_all(b.n.log, late).empty());
  // The index survives a reboot.
  Node again(b.f);
  ASSERT_EQ(again.boot(), Status::ok);
  LogFilter mid;
  mid.seq_min = kept[kept.size() / 2].seq;
  EXPECT_EQ(read_all(again.log, mid).front(), kept[kept.size() / 2]);
}

// mount(): N header reads, <= N more, one first record per index group and
// per sector walked back, one sector's records.
uint64_t mount_read_bound(uint32_t sectors, uint32_t span) {
  const uint32_t groups = (sectors + span - 1) / span;
  return 2ull * sectors + 1 + 2 * (groups + 2) + 2 * (4096 / 16) + 1;
}

TEST(LogStore, MountCostIsBoundedByTheSectorCount) {
  for (uint32_t size : {64u * 1024, 1024u * 1024, 4096u * 1024}) {
    Flash f(size);
    {
      Node n(f);
      ASSERT_EQ(n.boot(), Status::ok);
      fill(n.log, 0, size / 64, 80);
    }
    Node n(f);
    const uint64_t t0 = f.model.counters().transactions;
    ASSERT_EQ(n.boot(), Status::ok);
    const fl::MountReport& rep = n.log.mount_report();
    EXPECT_EQ(rep.sectors, size / 4096);
    EXPECT_LE(rep.storage_reads, mount_read_bound(rep.sectors, n.log.index_span())) << size;
    // In SPI transactions: one per read (none is longer than a page), plus
    // init's three; no program, no erase.
    EXPECT_LE(f.model.counters().transactions - t0, rep.storage_reads + 8);
    EXPECT_EQ(n.log.counters().sectors_prepared, 0u);
  }
}

// ------------------------------------------------------------------ failures

TEST(LogStore, AFailedProgramAbandonsTheSectorAndNothingIsProgrammedOverIt) {
  Flash f;
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  std::vector<Rec> want = fill(n.log, 0, 10, 50);
  // The bus dies at the next record's page program (after the driver's
  // erased-check read, write enable and its status read).
  f.spi.fail_after = static_cast<int64_t>(f.spi.transactions + 3);
  const Rec r = make(10);
  EXPECT_FALSE(n.log.append(r.type, r.ts, r.payload.data(), 50).ok());
  f.spi.fail_after = -1;
  EXPECT_EQ(n.log.counters().sectors_abandoned, 1u);
  const std::vector<Rec> more = fill(n.log, 11, 20, 50);
  ASSERT_EQ(more.size(), 9u);
  EXPECT_EQ(more.front().seq, 12u);  // the failed append spent 11
  want.insert(want.end(), more.begin(), more.end());
  EXPECT_EQ(read_all(n.log), want);
  EXPECT_EQ(f.model.counters().programs_over_unerased, 0u);
}

// A storage whose next read-back returns one bit wrong.
class FlakyRead final : public hal::Storage {
 public:
  explicit FlakyRead(hal::Storage& inner) : inner_(inner) {}
  hal::StorageGeometry geometry() const override { return inner_.geometry(); }
  Status read(uint32_t a, uint8_t* out, size_t n) override {
    const Status s = inner_.read(a, out, n);
    if (s == Status::ok && flip_next_read && n > 0) {
      out[n / 2] ^= 0x10;
      flip_next_read = false;
    }
    return s;
  }
  Status program(uint32_t a, const uint8_t* d, size_t n) override {
    if (flip_after_program) flip_next_read = true;
    flip_after_program = false;
    return inner_.program(a, d, n);
  }
  Status erase(uint32_t a) override { return inner_.erase(a); }
  bool flip_after_program = false;
  bool flip_next_read = false;

 private:
  hal::Storage& inner_;
};

TEST(LogStore, AVerifyMismatchIsAnErrorAndTheNextAppendMovesOn) {
  Flash f;
  SpiNor nor(f.spi);
  ASSERT_EQ(nor.init(), Status::ok);
  FlakyRead flaky(nor);
  LogStore log(flaky);
  ASSERT_EQ(log.mount(), Status::ok);
  fill(log, 0, 5, 40);
  flaky.flip_after_program = true;
  const Rec r = make(5);
  EXPECT_EQ(log.append(r.type, r.ts, r.payload.data(), 40).status(), Status::io_error);
  EXPECT_EQ(log.counters().verify_failures, 1u);
  fill(log, 6, 10, 40);
  // The record that read back wrong is on flash intact, so it is listed:
  // a failed append may or may not have left its record.
  const std::vector<Rec> got = read_all(log);
  EXPECT_EQ(got.size(), 10u);
  EXPECT_EQ(f.model.counters().programs_over_unerased, 0u);
}

// ------------------------------------------------------------------ regions and other storage

TEST(LogStore, ARegionLeavesTheRestOfTheFlashAlone) {
  Flash f(256 * 1024);
  LogConfig c;
  c.base = 64 * 1024;
  c.size = 64 * 1024;
  Node n(f, c);
  ASSERT_EQ(n.boot(), Status::ok);
  for (uint32_t i = 0; n.log.counters().sectors_recycled < 40; ++i) {
    const Rec r = make(i);
    ASSERT_TRUE(n.log.append(r.type, r.ts, r.payload.data(), r.payload.size()).ok());
  }
  const std::vector<uint32_t>& wear = f.model.sector_erases();
  for (uint32_t s = 0; s < wear.size(); ++s) {
    if (s >= 16 && s < 32)
      EXPECT_GE(wear[s], 2u) << s;
    else
      EXPECT_EQ(wear[s], 0u) << s;
  }
  for (uint32_t a = 0; a < 64 * 1024; ++a) ASSERT_EQ(f.model.cells()[a], 0xFF);
}

TEST(LogStore, RefusesGeometriesItCannotUse) {
  Flash f;
  LogConfig c;
  c.size = 8192;  // two sectors
  Node two(f, c);
  EXPECT_EQ(two.boot(), Status::invalid_argument);
  c.size = 0;
  c.base = 100;
  Node misaligned(f, c);
  EXPECT_EQ(misaligned.boot(), Status::invalid_argument);
  c.base = 0;
  c.size = 128 * 1024;  // past the end
  Node too_big(f, c);
  EXPECT_EQ(too_big.boot(), Status::invalid_argument);
  SpiNor not_initialized(f.spi);
  LogStore log(not_initialized);
  EXPECT_EQ(log.mount(), Status::no_device);
}

TEST(LogStore, WorksOverAnyNorStorageLikeTheInternalNvm) {
  FakeStorage nvm({65536, 512, 8192});  // SAMD51-like blocks
  std::vector<Rec> want;
  {
    LogStore log(nvm);
    ASSERT_EQ(log.mount(), Status::ok);
    want = fill(log, 0, 150);
  }
  LogStore log(nvm);
  ASSERT_EQ(log.mount(), Status::ok);
  const std::vector<Rec> got = read_all(log);
  ASSERT_FALSE(got.empty());
  const size_t first = want.size() - got.size();
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], want[first + i]);
}

TEST(LogStore, FormatStartsAnEmptyLogThatOldSectorsNeverRejoin) {
  Flash f;
  {
    Node n(f);
    ASSERT_EQ(n.boot(), Status::ok);
    fill(n.log, 0, 400);
    ASSERT_EQ(n.log.format(), Status::ok);
    EXPECT_TRUE(read_all(n.log).empty());
    fill(n.log, 0, 30);
  }
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  const std::vector<Rec> got = read_all(n.log);
  ASSERT_EQ(got.size(), 30u);
  EXPECT_EQ(got.front().seq, 1u);
  EXPECT_LT(n.log.ring_sectors(), 16u);
}

TEST(LogStore, RunsOnTheFullSizeW25Q128) {
  Flash f(16u << 20);
  Node n(f);
  ASSERT_EQ(n.boot(), Status::ok);
  EXPECT_EQ(n.log.sector_count(), 4096u);
  EXPECT_EQ(n.log.index_span(), 16u);
  const std::vector<Rec> want = fill(n.log, 0, 3000);
  Node again(f);
  ASSERT_EQ(again.boot(), Status::ok);
  EXPECT_LE(again.log.mount_report().storage_reads, mount_read_bound(4096, 16));
  LogFilter mid;
  mid.seq_min = want[2000].seq;
  mid.seq_max = want[2000].seq;
  const std::vector<Rec> got = read_all(again.log, mid);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.front(), want[2000]);
}

}  // namespace
