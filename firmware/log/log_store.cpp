#include "firmware/log/log_store.hpp"

namespace swarmsat::flight_log {

namespace {

bool all_erased(const uint8_t* p, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (p[i] != 0xFF) return false;
  return true;
}

bool same(const uint8_t* a, const uint8_t* b, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (a[i] != b[i]) return false;
  return true;
}

}  // namespace

// --- geometry and storage access ---------------------------------------------------

Status LogStore::configure() {
  const hal::StorageGeometry g = st_.geometry();
  if (g.size == 0) return Status::no_device;
  const uint32_t erase = g.erase_size;
  if (erase < 256 || (erase & (erase - 1)) != 0 || g.page_size == 0 || g.page_size > erase ||
      erase % g.page_size != 0)
    return Status::invalid_argument;
  const uint32_t size = cfg_.size != 0 ? cfg_.size : (g.size > cfg_.base ? g.size - cfg_.base : 0);
  if (cfg_.base % erase != 0 || size % erase != 0 || cfg_.base > g.size || size > g.size - cfg_.base)
    return Status::invalid_argument;
  const uint32_t n = size / erase;
  if (n < 3 || n > kMaxSectors) return Status::invalid_argument;
  base_ = cfg_.base;
  n_ = n;
  sector_size_ = erase;
  page_size_ = g.page_size;
  sector_log2_ = 0;
  while ((uint32_t{1} << sector_log2_) < erase) ++sector_log2_;
  span_ = (n + kIndexCapacity - 1) / kIndexCapacity;
  return Status::ok;
}

void LogStore::reset_state() {
  mounted_ = false;
  tail_ = 0;
  tail_epoch_ = 0;
  ring_len_ = 0;
  spare_clean_ = false;
  have_records_ = false;
  last_seq_ = 0;
  last_ts_ = 0;
  next_seq_ = 1;
  write_open_ = false;
  write_sector_ = 0;
  write_offset_ = 0;
  for (IndexEntry& e : index_) e = IndexEntry{0, 0, 0, kNoSector};
}

Status LogStore::rd(uint32_t addr, uint8_t* out, size_t len) {
  ++counters_.storage_reads;
  counters_.bytes_read += len;
  const Status s = st_.read(addr, out, len);
  if (s != Status::ok) ++counters_.storage_errors;
  return s;
}

Status LogStore::program_span(uint32_t addr, const uint8_t* data, size_t len) {
  // One program per page piece: hal::Storage programs never cross a page.
  for (size_t done = 0; done < len;) {
    const uint32_t a = addr + static_cast<uint32_t>(done);
    const size_t room = page_size_ - (a % page_size_);
    const size_t n = len - done < room ? len - done : room;
    const Status s = st_.program(a, data + done, n);
    if (s != Status::ok) {
      ++counters_.storage_errors;
      return s;
    }
    done += n;
  }
  return Status::ok;
}

LogStore::Rec LogStore::read_header(uint32_t sector, uint32_t& epoch, Status& err) {
  err = rd(addr_of(sector), buf_, kSectorHeaderSize);
  if (err != Status::ok) return Rec::error;
  return decode_sector_header(buf_, sector_log2_, epoch) ? Rec::valid : Rec::invalid;
}

LogStore::Rec LogStore::read_record(uint32_t sector, uint32_t offset, RecordHeader& h, uint8_t* payload,
                                    Status& err) {
  err = Status::ok;
  if (offset + kRecordHeaderSize > sector_size_) return Rec::invalid;
  const uint32_t a = addr_of(sector) + offset;
  err = rd(a, buf_, kRecordHeaderSize);
  if (err != Status::ok) return Rec::error;
  if (!parse_record_header(buf_, h) || offset + h.size() > sector_size_) return Rec::invalid;
  if (h.length > 0) {
    err = rd(a + kRecordHeaderSize, buf_ + kRecordHeaderSize, h.length);
    if (err != Status::ok) return Rec::error;
  }
  if (!record_crc_ok(h, buf_, buf_ + kRecordHeaderSize)) return Rec::invalid;
  if (payload)
    for (size_t i = 0; i < h.length; ++i) payload[i] = buf_[kRecordHeaderSize + i];
  return Rec::valid;
}

// --- preparing sectors (erase-ahead) ---------------------------------------------------

Status LogStore::prepare_sector(uint32_t sector, uint32_t epoch) {
  Status s = st_.erase(addr_of(sector));
  if (s != Status::ok) {
    ++counters_.storage_errors;
    return s;
  }
  uint8_t hdr[kSectorHeaderSize];
  encode_sector_header(epoch, sector_log2_, hdr);
  s = program_span(addr_of(sector), hdr, sizeof hdr);
  if (s != Status::ok) return s;
  // The header as written, and the first record slot still erased.
  s = rd(addr_of(sector), check_, 2 * kSectorHeaderSize);
  if (s != Status::ok) return s;
  if (!same(check_, hdr, kSectorHeaderSize) || !all_erased(check_ + kSectorHeaderSize, kSectorHeaderSize)) {
    ++counters_.verify_failures;
    return Status::io_error;
  }
  ++counters_.sectors_prepared;
  return Status::ok;
}

// Prepares the sector after the spare as the new spare. When the ring holds
// every sector, that is the tail: its records leave the log first.
Status LogStore::grow_ring() {
  const uint32_t t = (spare() + 1) % n_;
  const uint32_t epoch = tail_epoch_ + ring_len_;  // the spare's + 1
  if (ring_len_ == n_) {
    IndexEntry& e = index_[t / span_];
    if (e.sector == t) e.sector = kNoSector;
    tail_ = (tail_ + 1) % n_;
    ++tail_epoch_;
    --ring_len_;
    ++counters_.sectors_recycled;
  }
  const Status s = prepare_sector(t, epoch);
  if (s != Status::ok) return s;  // t stays outside the ring; the next try erases it again
  ++ring_len_;
  spare_clean_ = true;
  return Status::ok;
}

// The spare becomes the write sector, after the sector behind it is
// prepared: nothing is programmed into a sector until its successor is ready.
Status LogStore::open_next_sector() {
  Status s = Status::ok;
  if (!spare_clean_) {
    s = grow_ring();
    if (s != Status::ok) return s;
  }
  const uint32_t w = spare();
  s = grow_ring();
  if (s != Status::ok) return s;
  write_sector_ = w;
  write_offset_ = kSectorHeaderSize;
  write_open_ = true;
  return Status::ok;
}

// --- the index ----------------------------------------------------------------------

// Each entry covers span_ consecutive sectors and holds the first record of
// the lowest-numbered one that has records. The tail is always a candidate
// too, so a group whose indexed sector was recycled (or the group the ring
// wraps in) is still reached, by a walk of at most a group or two.
void LogStore::index_note(uint32_t sector, uint32_t seq, uint64_t ts) {
  IndexEntry& e = index_[sector / span_];
  if (e.sector != kNoSector && e.sector <= sector) return;
  e = IndexEntry{seq, static_cast<uint32_t>(ts), static_cast<uint16_t>(ts >> 32), static_cast<uint16_t>(sector)};
}

Status LogStore::build_index() {
  const uint32_t groups = (n_ + span_ - 1) / span_;
  for (uint32_t g = 0; g < groups; ++g) {
    for (uint32_t p = g * span_; p < n_ && p < (g + 1) * span_; ++p) {
      if (!in_ring(p) || (p == spare() && spare_clean_)) continue;
      RecordHeader h;
      Status err = Status::ok;
      const Rec r = read_record(p, kSectorHeaderSize, h, nullptr, err);
      if (r == Rec::error) return err;
      if (r == Rec::valid) {
        index_note(p, h.seq, h.timestamp_ms);
        break;
      }
    }
  }
  return Status::ok;
}

// --- mount and format -------------------------------------------------------------------

Status LogStore::format() {
  reset_state();
  Status s = configure();
  if (s != Status::ok) return s;
  bool found = false;
  uint32_t e_max = 0;
  for (uint32_t p = 0; p < n_; ++p) {
    uint32_t e = 0;
    const Rec r = read_header(p, e, s);
    if (r == Rec::error) return s;
    if (r == Rec::valid && (!found || e > e_max)) {
      found = true;
      e_max = e;
    }
  }
  // Above every epoch on flash by more than the ring's length: no old sector
  // can ever look like a continuation of the new ring.
  const uint32_t epoch = found ? e_max + n_ + 1 : 0;
  s = prepare_sector(0, epoch);
  if (s != Status::ok) return s;
  tail_ = 0;
  tail_epoch_ = epoch;
  ring_len_ = 1;
  spare_clean_ = true;
  mounted_ = true;
  ++counters_.formats;
  return Status::ok;
}

Status LogStore::mount(MountMode mode) {
  reset_state();
  ++counters_.mounts;
  report_ = MountReport{};
  const uint64_t reads0 = counters_.storage_reads;
  const uint64_t bytes0 = counters_.bytes_read;
  const auto done = [&](Status s) {
    report_.storage_reads = static_cast<uint32_t>(counters_.storage_reads - reads0);
    report_.bytes_read = static_cast<uint32_t>(counters_.bytes_read - bytes0);
    return s;
  };
  Status s = configure();
  if (s != Status::ok) return done(s);
  report_.sectors = n_;

  // Pass 1: the sector with the highest epoch is the spare (or the newest).
  bool found = false;
  uint32_t x = 0, e_max = 0;
  for (uint32_t p = 0; p < n_; ++p) {
    uint32_t e = 0;
    const Rec r = read_header(p, e, s);
    if (r == Rec::error) return done(s);
    if (r != Rec::valid) continue;
    ++report_.valid_sectors;
    if (!found || e > e_max) {
      found = true;
      x = p;
      e_max = e;
    }
  }
  if (!found) {
    if (!cfg_.format_if_blank) return done(Status::no_device);
    s = format();
    report_.formatted = s == Status::ok;
    return done(s);
  }

  // Pass 2: the ring is the run of sectors before it whose epochs count down.
  uint32_t len = 1;
  for (uint32_t k = 1; k < n_ && k <= e_max; ++k) {
    uint32_t e = 0;
    const Rec r = read_header((x + n_ - k) % n_, e, s);
    if (r == Rec::error) return done(s);
    if (r != Rec::valid || e != e_max - k) break;
    ++len;
  }
  tail_ = (x + n_ - (len - 1)) % n_;
  tail_epoch_ = e_max - (len - 1);
  ring_len_ = len;
  report_.ring_sectors = len;

  // A spare is erased past its header: nothing has been programmed into it,
  // because the sector after a write sector is always prepared first.
  s = rd(addr_of(x) + kSectorHeaderSize, check_, kRecordHeaderSize);
  if (s != Status::ok) return done(s);
  spare_clean_ = all_erased(check_, kRecordHeaderSize);

  // The newest sector with records: walking back from the spare.
  bool have_head = false;
  uint32_t head = 0;
  for (uint32_t back = spare_clean_ ? 1 : 0; back < ring_len_ && !have_head; ++back) {
    const uint32_t p = phys(ring_len_ - 1 - back);
    RecordHeader h;
    const Rec r = read_record(p, kSectorHeaderSize, h, nullptr, s);
    if (r == Rec::error) return done(s);
    if (r == Rec::valid) {
      have_head = true;
      head = p;
    }
  }
  uint32_t end = kSectorHeaderSize;
  if (have_head) {
    // Its records, up to the first that is not valid (a torn one, or erased).
    RecordHeader last;
    for (;;) {
      RecordHeader h;
      const Rec r = read_record(head, end, h, nullptr, s);
      if (r == Rec::error) return done(s);
      if (r != Rec::valid) break;
      last = h;
      end += static_cast<uint32_t>(h.size());
      ++report_.head_records;
    }
    // read_record left the bytes at `end` in buf_ when it read them.
    report_.torn_after_head = end + kRecordHeaderSize <= sector_size_ && !all_erased(buf_, kRecordHeaderSize);
    have_records_ = true;
    last_seq_ = last.seq;
    last_ts_ = last.timestamp_ms;
    next_seq_ = last.seq + 1;
  }

  s = build_index();
  if (s != Status::ok) return done(s);

  if (mode == MountMode::resume_if_clean && have_head && spare_clean_ && ring_len_ >= 2 &&
      head == phys(ring_len_ - 2) && !report_.torn_after_head) {
    bool clean = true;
    for (uint32_t off = end; clean && off < sector_size_;) {
      const uint32_t n = sector_size_ - off < kMaxRecordSize ? sector_size_ - off : kMaxRecordSize;
      s = rd(addr_of(head) + off, check_, n);
      if (s != Status::ok) return done(s);
      clean = all_erased(check_, n);
      off += n;
    }
    if (clean) {
      write_open_ = true;
      write_sector_ = head;
      write_offset_ = end;
      report_.resumed = true;
    }
  }
  if (have_head && !write_open_ && end + kRecordHeaderSize <= sector_size_) ++counters_.sectors_abandoned;
  mounted_ = true;
  return done(Status::ok);
}

// --- appending ---------------------------------------------------------------------------

Result<uint32_t> LogStore::append(uint8_t type, uint64_t timestamp_ms, const uint8_t* payload, size_t len) {
  if (!mounted_) {
    ++counters_.append_errors;
    return Status::no_device;
  }
  const size_t size = encode_record(type, next_seq_, timestamp_ms, payload, len, buf_, sizeof buf_);
  if (size == 0) {
    ++counters_.rejected;
    ++counters_.append_errors;
    return Status::invalid_argument;
  }
  if (!write_open_ || write_offset_ + size > sector_size_) {
    const Status s = open_next_sector();
    if (s != Status::ok) {
      ++counters_.append_errors;
      return s;
    }
  }
  const uint32_t addr = addr_of(write_sector_) + write_offset_;
  Status s = program_span(addr, buf_, size);
  if (s == Status::ok) s = rd(addr, check_, size);
  if (s == Status::ok && !same(check_, buf_, size)) {
    ++counters_.verify_failures;
    s = Status::io_error;
  }
  if (s != Status::ok) {
    // The area may hold part of the record: never program there again. The
    // number is spent too (a copy that reads back wrong may still be valid).
    ++counters_.append_errors;
    ++counters_.sectors_abandoned;
    write_open_ = false;
    ++next_seq_;
    return s;
  }
  const uint32_t seq = next_seq_++;
  if (write_offset_ == kSectorHeaderSize) index_note(write_sector_, seq, timestamp_ms);
  write_offset_ += static_cast<uint32_t>(size);
  have_records_ = true;
  last_seq_ = seq;
  last_ts_ = timestamp_ms;
  ++counters_.appends;
  return seq;
}

// --- reading ----------------------------------------------------------------------------

// Starts a cursor at the ring sector from which its first match can be
// reached: the latest indexed sector (or the tail) whose first record is
// before the filter's start, then forward sector by sector while the next
// sector's first record still is.
Status LogStore::position(LogCursor& c) {
  const LogFilter& f = c.filter_;
  const bool by_seq = f.seq_min > 0;
  const bool by_time = !by_seq && f.t_min_ms > 0;
  const auto before = [&](uint32_t seq, uint64_t ts) { return by_seq ? seq <= f.seq_min : ts < f.t_min_ms; };
  uint32_t best = 0;
  if (by_seq || by_time) {
    for (const IndexEntry& e : index_) {
      if (e.sector == kNoSector || !in_ring(e.sector) || !before(e.seq, e.ts())) continue;
      const uint32_t rp = ring_pos(e.sector);
      if (rp > best) best = rp;
    }
    for (uint32_t rp = best + 1; rp < ring_len_; ++rp) {
      RecordHeader h;
      Status err = Status::ok;
      const Rec r = read_record(phys(rp), kSectorHeaderSize, h, nullptr, err);
      if (r == Rec::error) return err;
      if (r == Rec::invalid) continue;  // a sector without records
      if (!before(h.seq, h.timestamp_ms)) break;
      best = rp;
    }
  }
  c.sector_ = phys(best);
  c.offset_ = kSectorHeaderSize;
  c.epoch_ = epoch_of(c.sector_);
  c.positioned_ = true;
  return Status::ok;
}

Result<bool> LogStore::next(LogCursor& c, LogRecord& out, uint32_t scan_budget) {
  if (!mounted_) return Status::no_device;
  if (c.done_) return false;
  if (!c.positioned_) {
    const Status s = position(c);
    if (s != Status::ok) return s;
  }
  const LogFilter& f = c.filter_;
  for (uint32_t looked = 0;; ++looked) {
    if (scan_budget != 0 && looked >= scan_budget) return Status::busy;
    if (!in_ring(c.sector_) || epoch_of(c.sector_) != c.epoch_) {
      // The writer recycled the sector under the cursor: restart at the oldest.
      ++c.overruns_;
      ++counters_.cursor_overruns;
      c.sector_ = tail_;
      c.offset_ = kSectorHeaderSize;
      c.epoch_ = tail_epoch_;
    }
    if (write_open_ && c.sector_ == write_sector_ && c.offset_ >= write_offset_) return false;
    RecordHeader h;
    Status err = Status::ok;
    const Rec r = read_record(c.sector_, c.offset_, h, out.payload, err);
    if (r == Rec::error) return err;
    if (r == Rec::invalid) {
      // The end of this sector's records (erased, torn or full).
      if (ring_pos(c.sector_) + 1 >= ring_len_) return false;
      c.sector_ = (c.sector_ + 1) % n_;
      c.offset_ = kSectorHeaderSize;
      ++c.epoch_;
      continue;
    }
    c.offset_ += static_cast<uint32_t>(h.size());
    if (h.seq > f.seq_max || h.timestamp_ms > f.t_max_ms) {
      c.done_ = true;
      return false;
    }
    if (h.seq < f.seq_min || h.timestamp_ms < f.t_min_ms || (f.types & type_bit(h.type)) == 0) continue;
    out.header = h;
    return true;
  }
}

}  // namespace swarmsat::flight_log
