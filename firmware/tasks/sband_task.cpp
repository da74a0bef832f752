#include "firmware/tasks/sband_task.hpp"

#include <cmath>

#include "firmware/core/line_writer.hpp"
#include "firmware/nav/solar_system.hpp"
#include "firmware/nav/time_frames.hpp"

namespace swarmsat::tasks {

namespace {

constexpr uint32_t kRangingLegBytes = 4;       // docs/sx1280.md: one ranging leg = a 4-byte LoRa frame
constexpr uint32_t kTurnaroundUs = 150;        // slave turnaround
constexpr uint32_t kMasterMarginUs = 4000;     // the master's deadline after the response leg
constexpr uint64_t kTickUs = 1000000;          // TeamKnowledge::tick
constexpr uint64_t kRadioRetryUs = 1000000;    // after a radio error
constexpr uint64_t kTxGuardUs = 2000;          // TX must end this long before a slot
constexpr int kMaxPacketsPerRun = 4;
constexpr uint64_t kPollEveryUs = 1000000;     // the chip's IRQ status at least this often without DIO1
constexpr double kShareOffsetVarM2 = 25.0;
constexpr double kReferenceMaxAgeS = 600.0;    // a teammate's shared state older than this is no range reference     // a fit is shared once its offset's sigma is below 5 m

uint8_t ranging_bw_code(drivers::Sx1280Bandwidth bw) {
  switch (bw) {
    case drivers::Sx1280Bandwidth::bw406:
      return comms::kRangingBw406;
    case drivers::Sx1280Bandwidth::bw1625:
      return comms::kRangingBw1625;
    default:
      return comms::kRangingBw812;
  }
}

int32_t clamp_i32(double v) {
  if (!(v == v)) return 0;
  if (v > 2147483647.0) return 2147483647;
  if (v < -2147483647.0) return -2147483647;
  return static_cast<int32_t>(std::lround(v));
}

}  // namespace

uint32_t sband_exchange_us(const drivers::Sx1280RangingConfig& rc) {
  const uint32_t leg = drivers::Sx1280::time_on_air_us(rc.spreading_factor, rc.bandwidth, rc.coding_rate,
                                                       rc.preamble_symbols, true, kRangingLegBytes);
  return 2 * leg + kTurnaroundUs + kMasterMarginUs;
}

uint16_t sband_slot_ms(const drivers::Sx1280RangingConfig& rc, uint16_t tolerance_ms) {
  const uint32_t us = sband_exchange_us(rc) + 2u * tolerance_ms * 1000u;
  const uint32_t ms = (us + 9999) / 10000 * 10;
  return static_cast<uint16_t>(ms < comms::kScheduleMinSlotMs ? comms::kScheduleMinSlotMs : ms);
}

SbandTask::SbandTask(drivers::Sx1280& radio, core::Scheduler& sched, SbandNavSource& nav, app::Console& console,
                     const char* node, comms::KeyRef crosslink_key, uint32_t epoch, const SbandConfig& cfg)
    : radio_(radio), sched_(sched), nav_(nav), console_(console), node_(node), cfg_(cfg), key_(crosslink_key),
      rx_(crosslink_key, cfg.own_id), seq_(epoch), team_(cfg.own_id, cfg.team), bulk_tx_(cfg.bulk) {
  if (cfg_.member_count > kSbandMaxMembers) cfg_.member_count = kSbandMaxMembers;
  if (cfg_.leader == 0 || !member(cfg_.leader)) {
    uint8_t lowest = 0xFF;
    for (size_t i = 0; i < cfg_.member_count; ++i)
      if (cfg_.members[i] < lowest) lowest = cfg_.members[i];
    cfg_.leader = lowest;
  }
  slot_ms_ = cfg_.slot_ms != 0 ? cfg_.slot_ms : sband_slot_ms(cfg_.ranging, cfg_.tolerance_ms);
  exchange_us_ = sband_exchange_us(cfg_.ranging);
  for (size_t i = 0; i < kSbandMaxMembers; ++i) {
    cal_[i] = nav::RangeCalibrator(cfg_.calibration);
    peers_[i].id = i < cfg_.member_count ? cfg_.members[i] : 0;
  }
  leader_ = cfg_.leader;
}

// ---------------------------------------------------------------- helpers

bool SbandTask::member(uint8_t id) const {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == id) return true;
  return false;
}

// Position in the handover rotation that starts at the preferred leader.
size_t SbandTask::rank(uint8_t id) const {
  size_t start = 0, at = kSbandMaxMembers;
  for (size_t i = 0; i < cfg_.member_count; ++i) {
    if (cfg_.members[i] == cfg_.leader) start = i;
    if (cfg_.members[i] == id) at = i;
  }
  if (at == kSbandMaxMembers) return kSbandMaxMembers;
  return (at + cfg_.member_count - start) % cfg_.member_count;
}

SbandPeerStats* SbandTask::peer_stats_mut(uint8_t id) {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (peers_[i].id == id && id != cfg_.own_id) return &peers_[i];
  return nullptr;
}

const SbandPeerStats* SbandTask::peer_stats(uint8_t id) const {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (peers_[i].id == id && id != cfg_.own_id) return &peers_[i];
  return nullptr;
}

const nav::RangeCalibrator* SbandTask::calibrator(uint8_t peer) const {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == peer && peer != cfg_.own_id) return &cal_[i];
  return nullptr;
}

Status SbandTask::set_range_fit(uint8_t peer, const nav::RangeFit& fit) {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == peer && peer != cfg_.own_id) return cal_[i].set(fit) ? Status::ok : Status::invalid_argument;
  return Status::invalid_argument;
}

double SbandTask::gps_s(uint64_t now_us, bool& known) const {
  double t = 0;
  known = nav_.gps_time_s(now_us, t);
  return known ? t : 0.0;
}

uint64_t SbandTask::frame_ms(uint64_t now_us) const {
  bool known = false;
  const double t = gps_s(now_us, known);
  return known ? static_cast<uint64_t>(t * 1000.0) : now_us / 1000;
}

// The Sun and Moon for the force model, once a minute (as the nav task).
void SbandTask::update_env(double t) {
  if (t - env_time_s_ <= 60.0 && t >= env_time_s_) return;
  const double week = std::floor(t / 604800.0);
  const double jd = nav::julian_date_of_gps(static_cast<uint32_t>(week), t - week * 604800.0);
  env_ = {nav::sun_position(jd), nav::moon_position(jd)};
  env_time_s_ = t;
}

uint32_t SbandTask::lora_toa_us(size_t len) const {
  return drivers::Sx1280::time_on_air_us(cfg_.lora.spreading_factor, cfg_.lora.bandwidth, cfg_.lora.coding_rate,
                                         cfg_.lora.preamble_symbols, cfg_.lora.crc, len);
}

void SbandTask::tx_failed(uint64_t now) {
  ++stats_.tx_failures;
  ++stats_.radio_errors;
  radio_state_ = Radio::off;
  radio_retry_us_ = now + kRadioRetryUs;
}

uint64_t SbandTask::next_slot_us() const {
  if (slot_next_ >= slot_count_) return core::Scheduler::kNever;
  return slots_[slot_next_].start_us;
}

// The radio must stay off the air from the first pending slot's start (the
// slave's listening start; a master's start is `tolerance` later) to the end
// of the schedule's ranging window.
uint64_t SbandTask::ranging_busy_until_us() const { return window_end_us_; }

size_t SbandTask::own_index() const {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == cfg_.own_id) return i;
  return 0;
}

// The earliest time >= now at which a frame of toa_us may start in our own
// turn: turns of turn_ms, round-robin in member order from the end of the
// last ranging window (before any schedule: from time 0 of our own clock).
uint64_t SbandTask::next_turn_us(uint64_t now, uint32_t toa_us) const {
  const uint64_t turn = uint64_t{cfg_.turn_ms} * 1000;
  const uint64_t round = turn * cfg_.member_count;
  if (turn == 0 || round == 0 || toa_us + kTxGuardUs > turn) return now;
  const uint64_t ref = window_end_us_;
  if (now < ref) return ref + own_index() * turn;
  const uint64_t rel = now - ref;
  const uint64_t mine = (rel / round) * round + own_index() * turn;  // our turn in this round
  if (rel >= mine && rel + toa_us + kTxGuardUs <= mine + turn) return now;
  return ref + (rel < mine ? mine : mine + round);
}

// ---------------------------------------------------------------- run

void SbandTask::stop() {
  if (radio_.state() != drivers::Sx1280State::off && radio_.sleep() != Status::ok) ++stats_.radio_errors;
  radio_state_ = Radio::off;
  radio_retry_us_ = 0;
  slot_count_ = slot_next_ = 0;
  tx_head_ = tx_count_ = 0;
  if (bulk_tx_.active()) bulk_tx_ = comms::BulkSender(cfg_.bulk);
  bulk_reported_ = true;
}

void SbandTask::run(const core::RunContext& ctx) {
  const uint64_t now = ctx.now_us;
  if (!started_) {
    started_ = true;
    last_schedule_us_ = now;
    next_cycle_us_ = now + uint64_t{cfg_.first_cycle_ms} * 1000;
    next_tick_us_ = now + kTickUs;
    next_stats_us_ = now + uint64_t{cfg_.stats_period_ms} * 1000;
    next_bulk_us_ = now + uint64_t{cfg_.bulk_first_s} * 1000000;
    next_team_report_us_ = now + uint64_t{cfg_.team_report_s} * 1000000;
    next_cal_share_us_ = now + uint64_t{cfg_.calibration_share_s} * 1000000;
  }
  if (radio_state_ == Radio::off && now >= radio_retry_us_ && radio_.state() == drivers::Sx1280State::off) {
    if (radio_.init(cfg_.lora) != Status::ok) {
      // Backing off (1, 2, 4 ... 512 s): a radio that is absent or dead is
      // not hammered every second; one that comes back is found again.
      const uint32_t doublings = stats_.radio_init_failures < 9 ? stats_.radio_init_failures : 9;
      ++stats_.radio_init_failures;
      radio_retry_us_ = now + (kRadioRetryUs << doublings);
    }
  }
  // The chip is asked what it finished only when DIO1 rose, an operation's
  // deadline passed, or a second went by without asking (a missed edge must
  // not leave a packet unread for ever): most runs are timer runs (slots,
  // turns, ticks), and each question is an SPI transaction.
  const bool dio1 = ctx.reason == core::Wake::event && (ctx.events & radio_.dio1_event()) != 0;
  const bool due = radio_state_ != Radio::rx && radio_state_ != Radio::off && now >= op_deadline_us_;
  if (dio1 || due || now >= last_poll_us_ + kPollEveryUs) {
    last_poll_us_ = now;
    handle_radio(now);
  }
  if (now >= next_tick_us_) {
    tick_team(now);
    next_tick_us_ += kTickUs;
    if (next_tick_us_ <= now) next_tick_us_ = now + kTickUs;
  }
  tick_bulk(now);
  if (cfg_.team_report_s != 0 && now >= next_team_report_us_) {
    team_lines(now);
    next_team_report_us_ = now + uint64_t{cfg_.team_report_s} * 1000000;
  }
  if (cfg_.calibration_share_s != 0 && now >= next_cal_share_us_) {
    share_calibrations(now);
    next_cal_share_us_ = now + uint64_t{cfg_.calibration_share_s} * 1000000;
  }
  if (now >= next_stats_us_) {
    stats_line(now);
    next_stats_us_ += uint64_t{cfg_.stats_period_ms} * 1000;
    if (next_stats_us_ <= now) next_stats_us_ = now + uint64_t{cfg_.stats_period_ms} * 1000;
  }
  check_leader(now);
  plan(now);

  // Next wake: DIO1, or the earliest deadline. Without a working radio only
  // the team tick, the stats and the radio's retry are due (the cycle and
  // the slots cannot move on, and would otherwise wake the task every ms).
  uint64_t wake = next_tick_us_;
  if (next_stats_us_ < wake) wake = next_stats_us_;
  if (radio_state_ == Radio::off) {
    if (radio_retry_us_ > now && radio_retry_us_ < wake) wake = radio_retry_us_;
    arm_wake(now, wake);
    return;
  }
  const uint64_t slot = next_slot_us();
  if (slot < wake) wake = slot;
  if (leading() && next_cycle_us_ < wake) wake = next_cycle_us_;
  if (!leading()) {
    const uint64_t silent = last_schedule_us_ + uint64_t{cfg_.silent_cycles} * cfg_.cycle_ms * 1000 +
                            uint64_t{cfg_.cycle_ms} * 100;
    if (silent < wake) wake = silent;
  }
  if (radio_state_ == Radio::tx || radio_state_ == Radio::master || radio_state_ == Radio::slave) {
    if (op_deadline_us_ < wake) wake = op_deadline_us_;
  } else if (tx_count_ > 0 || bulk_tx_.state() == comms::BulkState::sending) {
    uint64_t t = next_turn_us(now, 0);
    if (quiet_until_us_ > now && quiet_until_us_ > t) t = quiet_until_us_;
    if (t > now && t < wake) wake = t;
  }
  if (bulk_tx_.state() == comms::BulkState::awaiting_ack && bulk_tx_.ack_deadline_us() < wake)
    wake = bulk_tx_.ack_deadline_us();
  if (cfg_.bulk_peer != 0 && !bulk_tx_.active() && next_bulk_us_ < wake) wake = next_bulk_us_;
  if (leading() && next_cycle_us_ <= now) {
    const uint64_t t = next_turn_us(now, 0);  // the schedule waits for our turn too
    if (t > now && t < wake) wake = t;
  }
  arm_wake(now, wake);
}

void SbandTask::arm_wake(uint64_t now, uint64_t wake) {
  if (wake <= now) wake = now + 1000;
  wake_at_us_ = wake;
  const uint64_t dt = wake - now;
  sched_.wait_event(id_, radio_.dio1_event(), static_cast<uint32_t>(dt > 0xFFFFFFFFu ? 0xFFFFFFFFu : dt));
}

// What the radio finished (or not yet).
void SbandTask::handle_radio(uint64_t now) {
  switch (radio_state_) {
    case Radio::off:
      return;
    case Radio::tx: {
      const Status s = radio_.finish_tx();
      if (s == Status::busy) return;
      radio_state_ = Radio::off;
      const bool was_schedule = tx_kind_ == TxKind::schedule;
      if (tx_kind_ == TxKind::queued && tx_count_ > 0) {
        tx_head_ = (tx_head_ + 1) % kTxQueue;
        --tx_count_;
      }
      if (s != Status::ok) {
        ++stats_.tx_failures;
        if (tx_kind_ == TxKind::bulk) bulk_tx_.on_send_failed(now);
        return;
      }
      ++stats_.frames_tx;
      if (tx_kind_ == TxKind::bulk) bulk_tx_.on_sent(bulk_seq_pending_, now);
      if (was_schedule) {
        // Slots are timed from the frame's end, as the teammates time them.
        size_t n = 0;
        const uint64_t first = now + uint64_t{cfg_.schedule_offset_ms} * 1000;
        for (size_t i = 0; i < cfg_.member_count; ++i) {
          const uint8_t id = cfg_.members[i];
          if (id == cfg_.own_id) continue;
          slots_[n] = {first + uint64_t{n} * slot_ms_ * 1000 + uint64_t{cfg_.tolerance_ms} * 1000, id, true};
          ++n;
        }
        slot_count_ = n;
        slot_next_ = 0;
        window_end_us_ = first + uint64_t{n} * slot_ms_ * 1000;
      }
      return;
    }
    case Radio::master:
    case Radio::slave: {
      const Result<drivers::Sx1280RangingResult> r = radio_.finish_ranging();
      if (r.status() == Status::busy) return;
      const bool master = radio_state_ == Radio::master;
      radio_state_ = Radio::off;
      SbandPeerStats* p = peer_stats_mut(op_peer_);
      if (master) {
        if (r.ok()) {
          ++stats_.master_results;
          on_range_result(r.value(), op_peer_, now);
        } else {
          ++stats_.master_failures;
          if (p) ++p->bad_ranges;
          LineWriter<96> w;
          w.str("RANGE").kv("node", node_).kv("peer", op_peer_).kv("fail", hal::to_string(r.status()));
          w.kv("t_ms", now / 1000);
          console_.line(w);
        }
      } else {
        r.ok() ? ++stats_.slave_responses : ++stats_.slave_timeouts;
      }
      return;
    }
    case Radio::rx:
      for (int i = 0; i < kMaxPacketsPerRun; ++i) {
        float rssi = 0;
        const Result<drivers::Sx1280Packet> pk = radio_.read_packet(rxbuf_, sizeof rxbuf_);
        if (pk.status() == Status::busy) break;
        if (pk.status() == Status::crc_error) {
          ++stats_.crc_errors;
          continue;
        }
        if (!pk.ok()) {
          if (pk.status() != Status::overflow) {
            ++stats_.radio_errors;
            radio_state_ = Radio::off;
            break;
          }
          continue;
        }
        rssi = pk.value().rssi_dbm;
        on_frame(rxbuf_, pk.value().length, rssi, now);
      }
      return;
  }
}

// What the radio does next.
void SbandTask::plan(uint64_t now) {
  if (radio_.state() == drivers::Sx1280State::off) return;  // not initialised (retrying)
  if (radio_state_ == Radio::tx || radio_state_ == Radio::master || radio_state_ == Radio::slave) return;
  if (radio_state_ == Radio::off && now < radio_retry_us_) return;  // after a radio error: wait for the retry
  // A slot that is due.
  while (slot_next_ < slot_count_ && now >= slots_[slot_next_].start_us) {
    const uint64_t late_by = now - slots_[slot_next_].start_us;
    if (late_by > uint64_t{cfg_.tolerance_ms} * 1000) {
      ++stats_.slots_missed;
      ++slot_next_;
      continue;
    }
    start_slot(now);
    return;
  }
  // The leader's cycle.
  if (leading() && now >= next_cycle_us_ && now >= window_end_us_ && now >= quiet_until_us_ &&
      next_turn_us(now, lora_toa_us(comms::kCrosslinkMaxFrame)) == now) {
    send_schedule(now);
    if (radio_state_ == Radio::tx) return;
  }
  if (tx_count_ > 0 && now >= ranging_busy_until_us()) {
    if (start_tx_item(now)) return;
  }
  if (tx_count_ == 0 && bulk_tx_.state() == comms::BulkState::sending && now >= ranging_busy_until_us()) {
    if (start_bulk_chunk(now)) return;
  }
  if (radio_state_ != Radio::rx) listen(now);
}

void SbandTask::listen(uint64_t now) {
  if (radio_.start_rx(0) == Status::ok) {
    radio_state_ = Radio::rx;
  } else {
    ++stats_.radio_errors;
    radio_state_ = Radio::off;
    radio_retry_us_ = now + kRadioRetryUs;
  }
}

void SbandTask::start_slot(uint64_t now) {
  const Slot s = slots_[slot_next_++];
  drivers::Sx1280RangingConfig rc = cfg_.ranging;
  Status st;
  if (s.master) {
    rc.address = s.peer;
    st = radio_.start_ranging_master(rc);
    ++stats_.master_exchanges;
  } else {
    rc.address = cfg_.own_id;
    st = radio_.start_ranging_slave(rc, exchange_us_ + 2u * cfg_.tolerance_ms * 1000u);
    ++stats_.slave_windows;
  }
  if (st != Status::ok) {
    ++stats_.radio_errors;
    if (s.master) {
      ++stats_.master_failures;
      if (SbandPeerStats* p = peer_stats_mut(s.peer)) ++p->bad_ranges;
    }
    radio_state_ = Radio::off;
    radio_retry_us_ = now;
    return;
  }
  op_peer_ = s.peer;
  op_deadline_us_ = radio_.ranging_deadline_us();
  radio_state_ = s.master ? Radio::master : Radio::slave;
}

// Whether a frame of toa_us started now ends kTxGuardUs before the next slot
// begins. A master's entry is `tolerance` after its slot's start; a slave's is the start.
bool SbandTask::ends_before_slot(uint64_t now, uint32_t toa_us) const {
  const uint64_t slot = next_slot_us();
  if (slot == core::Scheduler::kNever) return true;
  const uint64_t lead = slots_[slot_next_].master ? cfg_.tolerance_ms * 1000u : 0u;
  return now + toa_us + kTxGuardUs <= slot - lead;
}

bool SbandTask::start_tx_item(uint64_t now) {
  const TxItem& it = txq_[tx_head_];
  const uint32_t toa = lora_toa_us(it.len);
  if (!ends_before_slot(now, toa) || (!it.immediate && next_turn_us(now, toa) != now)) {
    ++stats_.tx_deferred;
    return false;
  }
  if (!it.immediate && now < quiet_until_us_) {
    ++stats_.quiet_deferrals;
    return false;
  }
  const Result<uint32_t> r = radio_.start_tx(it.bytes, it.len);
  if (!r.ok()) {
    tx_head_ = (tx_head_ + 1) % kTxQueue;  // dropped: a resend is TeamKnowledge's business
    --tx_count_;
    tx_failed(now);
    return false;
  }
  radio_state_ = Radio::tx;
  tx_kind_ = TxKind::queued;
  op_deadline_us_ = radio_.tx_deadline_us();
  return true;
}

bool SbandTask::queue_bytes(const uint8_t* b, size_t len, bool front, bool immediate) {
  if (len == 0 || len > comms::kCrosslinkMaxFrame) return false;
  if (tx_count_ >= kTxQueue) {
    ++stats_.tx_queue_full;
    return false;
  }
  // The head may be on the air: a front insertion goes behind it then.
  size_t at;
  if (front && !(radio_state_ == Radio::tx && tx_kind_ == TxKind::queued)) {
    tx_head_ = (tx_head_ + kTxQueue - 1) % kTxQueue;
    at = tx_head_;
  } else if (front && tx_count_ > 0) {
    // Insert after the head: shift the rest back by one.
    for (size_t i = tx_count_; i > 1; --i) txq_[(tx_head_ + i) % kTxQueue] = txq_[(tx_head_ + i - 1) % kTxQueue];
    at = (tx_head_ + 1) % kTxQueue;
  } else {
    at = (tx_head_ + tx_count_) % kTxQueue;
  }
  txq_[at].len = static_cast<uint8_t>(len);
  txq_[at].immediate = immediate;
  for (size_t i = 0; i < len; ++i) txq_[at].bytes[i] = b[i];
  ++tx_count_;
  return true;
}

// frame_'s header for a frame of ours; begin_frame also takes the next
// sequence (false once the sequencer refuses: after 2^32 frames in a boot).
void SbandTask::set_header(comms::CrosslinkType type, uint8_t destination, uint8_t flags, uint64_t sequence) {
  frame_.header = {};
  frame_.header.type = type;
  frame_.header.flags = flags;
  frame_.header.source = cfg_.own_id;
  frame_.header.destination = destination;
  frame_.header.sequence = sequence;
}

bool SbandTask::begin_frame(comms::CrosslinkType type, uint8_t destination, uint8_t flags) {
  const Result<uint64_t> sq = seq_.next();
  if (!sq.ok()) return false;
  set_header(type, destination, flags, sq.value());
  return true;
}

bool SbandTask::queue(const comms::CrosslinkFrame& f, bool front, bool immediate) {
  const Result<size_t> n = comms::encode_crosslink(f, key_, txbuf_, sizeof txbuf_);
  if (!n.ok()) {
    ++stats_.tx_failures;
    return false;
  }
  return queue_bytes(txbuf_, n.value(), front, immediate);
}

// ---------------------------------------------------------------- schedule

void SbandTask::check_leader(uint64_t now) {
  if (leading()) return;
  const uint64_t silent = uint64_t{cfg_.silent_cycles} * cfg_.cycle_ms * 1000 + uint64_t{cfg_.cycle_ms} * 100;
  if (now < last_schedule_us_ + silent) return;
  // The next in the configured order takes over.
  size_t at = 0;
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == leader_) at = i;
  leader_ = cfg_.members[(at + 1) % cfg_.member_count];
  ++stats_.leader_changes;
  last_schedule_us_ = now;
  if (leading()) {
    ++stats_.takeovers;
    next_cycle_us_ = now;
  }
  LineWriter<96> w;
  w.str("SBAND").kv("node", node_).str(" leader=").u64(leader_).str(" reason=silence");
  console_.line(w);
}

void SbandTask::send_schedule(uint64_t now) {
  next_cycle_us_ += uint64_t{cfg_.cycle_ms} * 1000;
  if (next_cycle_us_ <= now) next_cycle_us_ = now + uint64_t{cfg_.cycle_ms} * 1000;
  ++stats_.cycles;
  comms::RangingSchedule s;
  s.leader = cfg_.own_id;
  s.next_leader = cfg_.own_id;
  s.schedule_seq = ++schedule_seq_;
  s.slot_ms = slot_ms_;
  s.rounds = 1;
  for (size_t i = 0; i < cfg_.member_count && s.count < comms::kScheduleMaxPeers; ++i)
    if (cfg_.members[i] != cfg_.own_id) s.peers[s.count++] = cfg_.members[i];
  if (s.count == 0) return;
  // start_gps_ms: the leader's GPS time of the first slot, for the log and
  // the ground; the teammates time the slots from the frame's end instead.
  const uint32_t toa_est = lora_toa_us(comms::kCrosslinkOverhead + comms::kScheduleFixedSize + s.count);
  bool known = false;
  const double t = gps_s(now, known);
  uint64_t start_ms = (known ? static_cast<uint64_t>(t * 1000.0) : comms::kCrosslinkGpsMsMin + now / 1000) +
                      toa_est / 1000 + cfg_.schedule_offset_ms;
  if (!comms::gps_ms_ok(start_ms)) start_ms = comms::kCrosslinkGpsMsMin;
  s.start_gps_ms = start_ms;
  if (!begin_frame(comms::CrosslinkType::ranging_schedule, comms::kCrosslinkBroadcast)) return;
  frame_.message.set(s);
  const Result<size_t> n = comms::encode_crosslink(frame_, key_, txbuf_, sizeof txbuf_);
  if (!n.ok()) return;
  last_schedule_us_ = now;
  const Result<uint32_t> r = radio_.start_tx(txbuf_, n.value());
  if (!r.ok()) {
    tx_failed(now);
    return;
  }
  ++stats_.schedules_sent;
  radio_state_ = Radio::tx;
  tx_kind_ = TxKind::schedule;
  op_deadline_us_ = radio_.tx_deadline_us();
}

void SbandTask::on_schedule(const comms::CrosslinkFrame& f, uint64_t now) {
  const comms::RangingSchedule& s = f.message.schedule;
  if (f.header.source != s.leader || !member(s.leader)) {
    ++stats_.schedules_ignored;
    return;
  }
  if (leading()) {
    if (rank(s.leader) >= rank(cfg_.own_id)) {
      ++stats_.schedules_ignored;  // it should step down when it hears ours
      return;
    }
    ++stats_.step_downs;
    slot_count_ = slot_next_ = 0;  // our own pending slots, if any, are dropped
  } else if (s.leader != leader_ && rank(s.leader) > rank(leader_) &&
             now < last_schedule_us_ + uint64_t{cfg_.silent_cycles} * cfg_.cycle_ms * 1000) {
    // A partitioned swarm has two leaders; one between them hears both.
    // It follows the earlier in the rotation while that one is heard, and
    // answers no slot of the other's (the two schedules' slots overlap).
    ++stats_.schedules_ignored;
    return;
  }
  if (s.leader != leader_) {
    leader_ = s.leader;
    ++stats_.leader_changes;
  }
  ++stats_.schedules_heard;
  last_schedule_us_ = now;
  if (s.schedule_seq > schedule_seq_) schedule_seq_ = s.schedule_seq;
  const uint64_t first = now + uint64_t{cfg_.schedule_offset_ms} * 1000;
  slot_count_ = slot_next_ = 0;
  for (size_t i = 0; i < s.count; ++i) {
    if (s.peers[i] != cfg_.own_id) continue;
    slots_[0] = {first + uint64_t{i} * s.slot_ms * 1000, s.leader, false};
    slot_count_ = 1;
  }
  window_end_us_ = first + uint64_t{s.count} * s.slot_ms * 1000 * s.rounds;
}

// ---------------------------------------------------------------- ranging

void SbandTask::on_range_result(const drivers::Sx1280RangingResult& r, uint8_t peer, uint64_t now) {
  size_t idx = kSbandMaxMembers;
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == peer) idx = i;
  if (idx == kSbandMaxMembers) return;
  SbandPeerStats& ps = peers_[idx];
  ++ps.good_ranges;
  ps.last_raw = r.raw;
  ps.last_fei_hz = r.freq_error_hz;
  const double raw_m = r.distance_mm / 1000.0;
  bool known = false;
  const double t = gps_s(now, known);

  flight_log::RangeRecord rec;
  rec.gps_ms = known ? static_cast<uint64_t>(t * 1000.0) : 0;
  rec.peer = peer;
  rec.sf = r.spreading_factor;
  rec.bw = ranging_bw_code(r.bandwidth);
  rec.raw = r.raw;
  rec.distance_mm = r.distance_mm;
  rec.rssi_dbm = r.rssi_dbm;
  rec.freq_error_hz = r.freq_error_hz;
  rec.calibration = r.calibration;

  // Both ends' states: the own filter and the teammate's shared state, each
  // carried linearly to the exchange's time.
  const nav::OrbitEkf<float>* own = nav_.own_filter();
  const nav::TeamKnowledge::Peer* tp = team_.peer(peer);
  nav::Vec3 peer_r{};
  double peer_var = 0;
  bool peer_ok = false;
  // The teammate's prediction is a reference only while it keeps sharing:
  // out of crosslink reach it is propagated on for hours, and fitting (or
  // navigating) against it corrupted the calibration (28 m, then 700 m RMS
  // past 40 km in vr3x-swarm).
  if (known && tp != nullptr && tp->theirs.valid() && std::fabs(t - tp->theirs.time_s()) < 5.0 &&
      t - tp->theirs.origin().t_s <= kReferenceMaxAgeS) {
    peer_r = tp->theirs.position() + tp->theirs.velocity() * (t - tp->theirs.time_s());
    const double s = tp->theirs.origin().pos_sigma_m;
    peer_var = s * s;
    peer_ok = true;
  }
  // The chaser's own filter is made of these ranges: no pairs from it (the
  // fit learnt while it had GPS stays as it was).
  nav::OrbitEkf<float>* rel = nav_.relative_filter();
  if (rel == nullptr && peer_ok && own != nullptr && own->initialised() && std::fabs(t - own->time_s()) < 5.0) {
    const nav::Vec3 own_r = own->position() + own->velocity() * (t - own->time_s());
    const nav::Vec3 d = own_r - peer_r;
    const double ref = nav::norm(d);
    if (ref > 1.0) {
      const double u[3] = {d.x / ref, d.y / ref, d.z / ref};
      double var = peer_var;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) var += u[i] * static_cast<double>(own->covariance(i, j)) * u[j];
      if (cal_[idx].add(raw_m, ref, var)) ++stats_.calibration_pairs;
      rec.reference_mm = clamp_i32(ref * 1000.0);
      rec.flags |= flight_log::kRangeFlagReference;
    }
  }
  const double cal_m = cal_[idx].calibrated(raw_m);
  rec.calibrated_mm = clamp_i32(cal_m * 1000.0);

  // Relative navigation: exactly when the nav source gives a relative filter
  // (a chaser without GPS) do ranges go into it; a GPS filter is never coupled
  // to them. Forward only (the nav task coasts it 2 s behind the clock). The
  // teammate's position is its shared state as propagated here, which may be
  // up to the share tolerance off: half of it counts as its 1-sigma.
  // Common mode: the first teammate in member order is the reference whose
  // new shared states, against our prediction of them, show what the
  // on-board model missed since its last (the field beyond J2, drag); the
  // chaser, a few km away, missed the same, so its filter is moved by it too
  // (docs/navigation.md, "Chaser"). One reference only: two would count it
  // twice. Taken with GPS too, so that the chaser starts from none pending.
  const uint8_t ref = cfg_.members[0] != cfg_.own_id ? cfg_.members[0] : cfg_.members[1];
  nav::Vec3 dr, dv;
  double from_s = 0;
  const bool common = team_.take_surprise(ref, dr, dv, from_s) && nav::norm(dr) < 100.0 && nav::norm(dv) < 1.0;
  if (rel != nullptr && common && from_s >= nav_.relative_since_s()) rel->shift(dr, dv);
  if (rel != nullptr && peer_ok) {
    nav::OrbitEkf<float>* f = rel;
    if (f->initialised() && t >= f->time_s() && t - f->time_s() < 30.0) {
      update_env(t);
      f->predict_to(t, env_);
      const double tol = 0.5 * cfg_.team.tolerance_m;
      const double var = cfg_.calibration.sigma_raw_m * cfg_.calibration.sigma_raw_m +
                         cal_[idx].calibrated_variance(raw_m) + peer_var + tol * tol;
      if (f->update_range(peer_r, cal_m, var, true)) {  // in plane: the cross-track is the common mode's
        ++stats_.relative_updates;
        rec.flags |= flight_log::kRangeFlagChaser;
      }
    }
  }

  LineWriter<192> w;
  w.str("RANGE").kv("node", node_).kv("peer", peer).str(" raw=").i64(r.raw).str(" mm=").i64(r.distance_mm);
  w.str(" cal_mm=").i64(rec.calibrated_mm);
  w.str(" rssi=").fixed(static_cast<int64_t>(std::lround(r.rssi_dbm * 10.0f)), 1);
  w.str(" fei=").i64(r.freq_error_hz).kv("t_ms", now / 1000);
  console_.line(w);
  if (range_sink_ != nullptr) range_sink_->on_range(rec, now);
}

// ---------------------------------------------------------------- crosslink

void SbandTask::on_frame(const uint8_t* buf, size_t len, float rssi, uint64_t now) {
  ++stats_.frames_rx;
  const comms::CrosslinkVerdict v = rx_.receive(buf, len, frame_);
  if (!v.accepted) {
    ++stats_.frames_rejected;
    ++stats_.rejected_by_reason[static_cast<size_t>(v.reason)];
    // A teammate's bulk burst to a third: keep off the air until its next
    // chunk (or the ack that ends it) has gone. The header is read before
    // the tag is checked, so at worst a forged frame costs one frame time.
    if (v.reason == comms::CrosslinkReject::not_for_us && len >= 5 &&
        buf[1] == static_cast<uint8_t>(comms::CrosslinkType::bulk)) {
      const bool last = (buf[2] & comms::kCrosslinkAckRequested) != 0;
      const uint64_t until =
          now + lora_toa_us(last ? comms::kCrosslinkOverhead + comms::kAckPayloadSize : comms::kCrosslinkMaxFrame) +
          2 * kTxGuardUs;
      if (until > quiet_until_us_) quiet_until_us_ = until;
    }
    // A duplicate the sender resent because our ack was lost: ack again, never act again.
    if (v.authentic && v.reason == comms::CrosslinkReject::replay &&
        (frame_.header.flags & comms::kCrosslinkAckRequested) != 0 &&
        frame_.header.type != comms::CrosslinkType::ack) {
      ++stats_.replays_acked;
    } else {
      return;
    }
  } else {
    if (SbandPeerStats* p = peer_stats_mut(frame_.header.source)) {
      ++p->good_frames;
      p->last_frame_ms = frame_ms(now);
      p->last_rssi_dbm = rssi;
    }
    bool known = false;
    const double t = gps_s(now, known);
    switch (frame_.header.type) {
      case comms::CrosslinkType::state_share: {
        const comms::StateEstimate e = comms::dequantise_state(frame_.message.state);
        nav::SharedState s;
        s.id = frame_.header.source;
        s.t_s = static_cast<double>(e.gps_ms) / 1000.0;
        s.r = {e.r_m[0], e.r_m[1], e.r_m[2]};
        s.v = {e.v_mps[0], e.v_mps[1], e.v_mps[2]};
        s.params = {e.drag_b, e.srp_c};
        s.pos_sigma_m = static_cast<float>(std::fmax(e.sigma[0], std::fmax(e.sigma[1], e.sigma[2])));
        s.vel_sigma_mps = static_cast<float>(std::fmax(e.sigma[3], std::fmax(e.sigma[4], e.sigma[5])));
        team_.on_state(s, known ? t : s.t_s);
        ++stats_.states_received;
        break;
      }
      case comms::CrosslinkType::ack:
        ++stats_.acks_received;
        if (frame_.message.ack.acked_type == comms::CrosslinkType::state_share && known)
          team_.on_ack(frame_.header.source, static_cast<uint16_t>(frame_.message.ack.acked_sequence), t);
        if (frame_.message.ack.acked_type == comms::CrosslinkType::bulk && bulk_tx_.active() &&
            frame_.header.source == bulk_tx_.peer())
          bulk_tx_.on_ack(frame_.message.ack.acked_sequence, frame_.message.ack.received, now);
        break;
      case comms::CrosslinkType::ranging_schedule:
        on_schedule(frame_, now);
        break;
      case comms::CrosslinkType::relay:
        on_relay(frame_, now);
        break;
      case comms::CrosslinkType::bulk:
        on_bulk_frame(frame_, now);
        break;
      case comms::CrosslinkType::range_calibration:
        on_calibration(frame_);
        break;
    }
    if ((frame_.header.flags & comms::kCrosslinkAckRequested) == 0 || frame_.header.type == comms::CrosslinkType::ack)
      return;
  }
  // The ack: to the frame's source, for its type and sequence.
  comms::CrosslinkAck a;
  a.acked_type = frame_.header.type;
  a.acked_sequence = frame_.header.sequence;
  a.received = rx_.peers().received_before(frame_.header.source, frame_.header.sequence);
  const uint8_t to = frame_.header.source;
  if (!begin_frame(comms::CrosslinkType::ack, to)) return;
  comms::CrosslinkFrame& f = frame_;
  f.message.set(a);
  // The ack that ends a bulk burst goes at once: the sender waits for it,
  // and the third member keeps quiet for it.
  if (queue(f, true, a.acked_type == comms::CrosslinkType::bulk)) ++stats_.acks_sent;
}

// ---------------------------------------------------------------- bulk

void SbandTask::on_bulk_frame(const comms::CrosslinkFrame& f, uint64_t now) {
  ++stats_.bulk_chunks;
  if (relay_sink_ != nullptr) relay_sink_->on_bulk_chunk(f.message.bulk, f.header.source, now);
  comms::BulkReceiver* rx = nullptr;
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == f.header.source) rx = &bulk_rx_[i];
  if (rx == nullptr || rx->on_chunk(f.message.bulk, f.header.source, now) != comms::BulkChunkVerdict::complete) return;
  ++stats_.bulk_received;
  LineWriter<192> w;
  w.str("BULK").kv("node", node_).kv("from", rx->from()).kv("id", rx->id()).kv("bytes", rx->bytes());
  w.kv("chunks", rx->chunks()).kv("dup", rx->duplicates()).kv("errors", rx->data_errors());
  w.kv("dur_ms", (rx->last_us() - rx->first_us()) / 1000).kv("t_ms", now / 1000);
  console_.line(w);
}

const comms::BulkReceiver* SbandTask::bulk_receiver(uint8_t from) const {
  for (size_t i = 0; i < cfg_.member_count; ++i)
    if (cfg_.members[i] == from && from != cfg_.own_id) return &bulk_rx_[i];
  return nullptr;
}

// Starts the link test when due, reports a session that ended.
void SbandTask::tick_bulk(uint64_t now) {
  bulk_tx_.tick(now);
  const comms::BulkState st = bulk_tx_.state();
  if (!bulk_reported_ && (st == comms::BulkState::complete || st == comms::BulkState::failed)) {
    bulk_reported_ = true;
    const bool ok = bulk_tx_.state() == comms::BulkState::complete;
    ok ? ++stats_.bulk_complete : ++stats_.bulk_failed;
    // The LoRa bit rate before coding, SF * BW / 2^SF: what the goodput is a fraction of.
    const uint32_t raw_bps = static_cast<uint32_t>(
        uint64_t{cfg_.lora.spreading_factor} * drivers::sx1280_bandwidth_hz(cfg_.lora.bandwidth) >>
        cfg_.lora.spreading_factor);
    LineWriter<256> w;
    w.str("BULKTX").kv("node", node_).kv("peer", bulk_tx_.peer()).kv("id", bulk_tx_.id());
    w.kv("result", ok ? "complete" : "failed").kv("bytes", bulk_tx_.acked_bytes()).kv("total", bulk_tx_.total());
    w.kv("chunks", bulk_tx_.chunks_sent()).kv("resent", bulk_tx_.chunks_resent()).kv("bursts", bulk_tx_.bursts());
    w.kv("silent", bulk_tx_.silent_bursts()).kv("start_ms", bulk_tx_.started_us() / 1000);
    w.kv("dur_ms", (bulk_tx_.ended_us() - bulk_tx_.started_us()) / 1000).kv("raw_bps", raw_bps);
    w.kv("t_ms", now / 1000);
    console_.line(w);
  }
  if (cfg_.bulk_peer == 0 || bulk_tx_.active() || now < next_bulk_us_ || radio_state_ == Radio::off) return;
  next_bulk_us_ = now + uint64_t{cfg_.bulk_period_s} * 1000000;
  uint8_t peer = cfg_.bulk_peer;
  for (size_t k = 0; peer == comms::kCrosslinkBroadcast && k < cfg_.member_count; ++k) {  // each teammate in turn
    const uint8_t id = cfg_.members[bulk_rotation_++ % cfg_.member_count];
    if (id != cfg_.own_id) peer = id;
  }
  if (!member(peer) || peer == cfg_.own_id) return;
  ++bulk_count_;
  // The id names the transfer with our id and a count.
  const uint32_t id = (uint32_t{cfg_.own_id} << 24) | (bulk_count_ & 0xFFFFFFu);
  if (bulk_tx_.start(id, peer, comms::kBulkKindLinkTest, cfg_.bulk_bytes, now)) {
    ++stats_.bulk_sessions;
    bulk_reported_ = false;
  }
}

// A burst's first chunk waits for our turn; the rest follow back to back
// (the teammates keep quiet while they hear them). None crosses a slot.
bool SbandTask::start_bulk_chunk(uint64_t now) {
  comms::BulkChunk& c = frame_.message.bulk;
  frame_.message.set(comms::BulkChunk{});
  bool last = false;
  if (!bulk_tx_.next_chunk(c, last)) return false;
  const size_t len = comms::kCrosslinkOverhead + comms::kBulkFixedSize + c.length;
  const uint32_t toa = lora_toa_us(len);
  if (!ends_before_slot(now, toa)) return false;
  if (!bulk_tx_.mid_burst() && (next_turn_us(now, toa) != now || now < quiet_until_us_)) return false;
  comms::fill_bulk_test(c.transfer_id, c.offset, c.data, c.length);
  if (!begin_frame(comms::CrosslinkType::bulk, bulk_tx_.peer(), last ? comms::kCrosslinkAckRequested : 0))
    return false;
  const Result<size_t> n = comms::encode_crosslink(frame_, key_, txbuf_, sizeof txbuf_);
  if (!n.ok()) return false;
  const Result<uint32_t> r = radio_.start_tx(txbuf_, n.value());
  if (!r.ok()) {
    bulk_tx_.on_send_failed(now);
    tx_failed(now);
    return false;
  }
  bulk_seq_pending_ = frame_.header.sequence;
  radio_state_ = Radio::tx;
  tx_kind_ = TxKind::bulk;
  op_deadline_us_ = radio_.tx_deadline_us();
  return true;
}

// ---------------------------------------------------------------- calibration sharing

// A teammate's fit of our pair: adopted while our own calibrator has none
// (the slave of a pair never calibrates; it uses the master's after a handover).
void SbandTask::on_calibration(const comms::CrosslinkFrame& f) {
  const comms::RangeCalibration& c = f.message.calibration;
  ++stats_.calibrations_heard;
  if (SbandPeerStats* p = peer_stats_mut(f.header.source)) ++p->calibrations_heard;
  bool adopted = false;
  if (c.peer == cfg_.own_id && c.sf == cfg_.ranging.spreading_factor && c.bw == ranging_bw_code(cfg_.ranging.bandwidth)) {
    for (size_t i = 0; i < cfg_.member_count; ++i) {
      const nav::RangeCalibrationStats& st = cal_[i].stats();
      if (cfg_.members[i] != f.header.source || st.accepted != 0 || st.set_by_command != 0) continue;
      const comms::RangeCalibrationSi si = comms::dequantise_calibration(c);
      nav::RangeFit fit;
      fit.a = si.a;
      fit.b = si.b_m;
      fit.var_a = si.sigma_a * si.sigma_a;
      fit.var_b = si.sigma_b_m * si.sigma_b_m;
      fit.cov_ab = si.rho * si.sigma_a * si.sigma_b_m;
      adopted = cal_[i].set(fit);
    }
  }
  if (adopted) ++stats_.calibrations_adopted;
  LineWriter<160> w;
  w.str("XCAL").kv("node", node_).kv("from", f.header.source).kv("peer", c.peer);
  w.str(" scale_ppb=").i64(c.scale_ppb).str(" offset_mm=").i64(c.offset_mm).kv("samples", c.samples);
  w.kv("adopted", adopted ? 1u : 0u);
  console_.line(w);
}

// Our converged fits, one frame per teammate, to that teammate.
void SbandTask::share_calibrations(uint64_t now) {
  bool known = false;
  const double t = gps_s(now, known);
  if (!known) return;
  for (size_t i = 0; i < cfg_.member_count; ++i) {
    const nav::RangeFit& fit = cal_[i].fit();
    // Converged: past the gate's warm-up, the offset known to a few metres.
    if (cfg_.members[i] == cfg_.own_id || cal_[i].stats().accepted < cal_[i].config().gate_after ||
        !(fit.var_b < kShareOffsetVarM2))
      continue;
    comms::RangeCalibrationSi si;
    si.peer = cfg_.members[i];
    si.sf = cfg_.ranging.spreading_factor;
    si.bw = ranging_bw_code(cfg_.ranging.bandwidth);
    si.gps_ms = static_cast<uint64_t>(t * 1000.0);
    si.a = fit.a;
    si.b_m = fit.b;
    si.sigma_a = std::sqrt(fit.var_a);
    si.sigma_b_m = std::sqrt(fit.var_b);
    si.rho = fit.var_a > 0 && fit.var_b > 0 ? fit.cov_ab / std::sqrt(fit.var_a * fit.var_b) : 0.0;
    const uint32_t n = cal_[i].stats().accepted;
    si.samples = static_cast<uint16_t>(n > 0xFFFF ? 0xFFFF : n);
    const Result<comms::RangeCalibration> q = comms::quantise_calibration(si);
    if (!q.ok()) continue;
    if (!begin_frame(comms::CrosslinkType::range_calibration, cfg_.members[i])) return;
    frame_.message.set(q.value());
    if (queue(frame_)) ++stats_.calibrations_sent;
  }
}

void SbandTask::on_relay(const comms::CrosslinkFrame& f, uint64_t now) {
  const comms::RelayMessage& m = f.message.relay;
  for (const Seen& s : seen_)
    if (s.origin == m.origin && s.id == m.message_id) {
      ++stats_.relays_duplicate;
      return;
    }
  seen_[seen_next_] = {m.origin, m.message_id};
  seen_next_ = (seen_next_ + 1) % kRelaySeen;
  if (m.origin == cfg_.own_id) return;  // our own, echoed (the table forgot it)
  ++stats_.relays_to_ground;
  if (relay_sink_ != nullptr) relay_sink_->on_ground_relay(m, f.header.source, now);
  if (m.hop_limit == 0) return;
  comms::CrosslinkFrame& out = frame_;  // f aliases frame_: the message is kept, the header rewritten
  const uint8_t hops = static_cast<uint8_t>(m.hop_limit - 1);
  if (!begin_frame(comms::CrosslinkType::relay, comms::kCrosslinkBroadcast)) return;
  out.message.relay.hop_limit = hops;
  if (queue(out)) ++stats_.relays_forwarded;
}

bool SbandTask::send_relay(uint8_t kind, const uint8_t* data, size_t len, uint64_t now_us) {
  (void)now_us;
  if (data == nullptr || len == 0 || len > comms::kRelayMaxPayload) return false;
  const Result<uint64_t> sq = seq_.next();
  if (!sq.ok()) return false;
  comms::RelayMessage m;
  m.origin = cfg_.own_id;
  m.hop_limit = cfg_.relay_hops > comms::kRelayMaxHops ? comms::kRelayMaxHops : cfg_.relay_hops;
  m.kind = kind;
  m.message_id = sq.value();
  m.length = static_cast<uint8_t>(len);
  for (size_t i = 0; i < len; ++i) m.payload[i] = data[i];
  set_header(comms::CrosslinkType::relay, comms::kCrosslinkBroadcast, 0, sq.value());
  frame_.message.set(m);
  if (!queue(frame_)) return false;
  seen_[seen_next_] = {m.origin, m.message_id};
  seen_next_ = (seen_next_ + 1) % kRelaySeen;
  ++stats_.relays_originated;
  return true;
}

// What we share of ourselves: the filter's estimate with the sigmas of its
// covariance diagonal, or (share_fixes) the latest raw fix with the
// receiver's sigmas and the filter's model parameters.
bool SbandTask::own_state(nav::SharedState& own, double sig[8]) const {
  const nav::OrbitEkf<float>* f = nav_.own_filter();
  if (f == nullptr || !f->initialised()) return false;
  for (int i = 0; i < 8; ++i) {
    const double c = static_cast<double>(f->covariance(i, i));
    sig[i] = c > 0 ? std::sqrt(c) : 0.0;
  }
  own.id = cfg_.own_id;
  own.params = f->params();
  if (cfg_.share_fixes) {
    if (!nav_.latest_fix(own)) return false;
    for (int i = 0; i < 3; ++i) {
      sig[i] = own.pos_sigma_m;
      sig[3 + i] = own.vel_sigma_mps;
    }
    return true;
  }
  own.t_s = f->time_s();
  own.r = f->position();
  own.v = f->velocity();
  own.pos_sigma_m = static_cast<float>(std::fmax(sig[0], std::fmax(sig[1], sig[2])));
  own.vel_sigma_mps = static_cast<float>(std::fmax(sig[3], std::fmax(sig[4], sig[5])));
  return true;
}

void SbandTask::tick_team(uint64_t now) {
  bool known = false;
  const double t = gps_s(now, known);
  nav::SharedState own;
  double sig[8];
  if (!known || !own_state(own, sig)) return;  // nothing to share
  update_env(t);
  const nav::TeamKnowledge::Action a = team_.tick(t, own, env_);
  if (a == nav::TeamKnowledge::Action::none) return;
  if (a == nav::TeamKnowledge::Action::resend && have_last_state_) {
    // The identical bytes: the teammate that has it already acks its replay.
    if (queue_bytes(last_state_.bytes, last_state_.len)) {
      ++stats_.resends;
      team_.on_sent(last_shared_, last_share_seq_, t);
    }
    return;
  }
  comms::StateEstimate e;
  e.gps_ms = static_cast<uint64_t>(std::llround(own.t_s * 1000.0));
  e.r_m[0] = own.r.x, e.r_m[1] = own.r.y, e.r_m[2] = own.r.z;
  e.v_mps[0] = own.v.x, e.v_mps[1] = own.v.y, e.v_mps[2] = own.v.z;
  e.drag_b = own.params.drag_b;
  e.srp_c = own.params.srp_c;
  for (int i = 0; i < 8; ++i) e.sigma[i] = sig[i];
  const Result<comms::StateShare> q = comms::quantise_state(e);
  if (!q.ok()) return;
  if (!begin_frame(comms::CrosslinkType::state_share, comms::kCrosslinkBroadcast, comms::kCrosslinkAckRequested))
    return;
  frame_.message.set(q.value());
  const Result<size_t> n = comms::encode_crosslink(frame_, key_, last_state_.bytes, sizeof last_state_.bytes);
  if (!n.ok()) return;
  last_state_.len = static_cast<uint8_t>(n.value());
  have_last_state_ = true;
  if (!queue_bytes(last_state_.bytes, last_state_.len)) return;
  last_shared_ = own;
  last_share_seq_ = static_cast<uint16_t>(frame_.header.sequence);
  team_.on_sent(own, last_share_seq_, t);
  ++stats_.states_sent;
  LineWriter<160> w;
  w.str("SHARE").kv("node", node_).kv("seq", last_share_seq_).kv("gps_ms", e.gps_ms);
  w.kv("src", cfg_.share_fixes ? "fix" : "ekf");
  w.kv("worst_cm", static_cast<uint64_t>(team_.worst_prediction_error_m() * 100.0)).kv("t_ms", now / 1000);
  console_.line(w);
}

// Each teammate's position as we predict it (ECEF, at the prediction's
// time): the simulator holds it against the truth, the ground against its
// own orbit determination.
void SbandTask::team_lines(uint64_t now) {
  for (size_t i = 0; i < cfg_.member_count; ++i) {
    const nav::TeamKnowledge::Peer* p = team_.peer(cfg_.members[i]);
    if (cfg_.members[i] == cfg_.own_id || p == nullptr || !p->theirs.valid()) continue;
    const double t = p->theirs.time_s();
    const double week = std::floor(t / 604800.0);
    const double jd = nav::julian_date_of_gps(static_cast<uint32_t>(week), t - week * 604800.0);
    nav::Vec3 re, ve;
    nav::eci_to_ecef(nav::gmst_rad(jd), p->theirs.position(), p->theirs.velocity(), re, ve);
    LineWriter<192> w;
    w.str("TEAM").kv("node", node_).kv("peer", cfg_.members[i]).kv("gps_ms", static_cast<uint64_t>(t * 1000.0));
    w.str(" x_cm=").i64(static_cast<int64_t>(re.x * 100.0)).str(" y_cm=").i64(static_cast<int64_t>(re.y * 100.0));
    w.str(" z_cm=").i64(static_cast<int64_t>(re.z * 100.0));
    w.kv("age_s", static_cast<uint64_t>(t > p->theirs.origin().t_s ? t - p->theirs.origin().t_s : 0.0));
    w.kv("heard_s", static_cast<uint64_t>(t > p->last_heard_s ? t - p->last_heard_s : 0.0));
    w.kv("tol_cm", static_cast<uint64_t>(team_.config().tolerance_m * 100.0)).kv("t_ms", now / 1000);
    console_.line(w);
  }
}

// ---------------------------------------------------------------- status

size_t SbandTask::teammates(uint8_t* ids, size_t max) const {
  size_t n = 0;
  for (size_t i = 0; i < cfg_.member_count && n < max; ++i) {
    const SbandPeerStats& p = peers_[i];
    if (p.id == cfg_.own_id) continue;
    if (p.good_frames == 0 && p.good_ranges == 0 && p.bad_ranges == 0) continue;
    ids[n++] = p.id;
  }
  return n;
}

bool SbandTask::range_summary(uint8_t peer, comms::RangeSummary& out) const {
  const SbandPeerStats* p = peer_stats(peer);
  if (p == nullptr) return false;
  out.good_exchanges = p->good_ranges;
  out.bad_exchanges = p->bad_ranges;
  out.last_range_raw = static_cast<uint32_t>(p->last_raw) & 0xFFFFFFu;
  out.freq_error_raw = static_cast<uint32_t>(p->last_fei_hz) & 0xFFFFFFu;
  return true;
}

bool SbandTask::crosslink_summary(uint8_t peer, comms::CrosslinkSummary& out) const {
  const SbandPeerStats* p = peer_stats(peer);
  if (p == nullptr) return false;
  out.good_uhf = 0;  // the UHF side is not this task's
  out.good_sband = p->good_frames;
  out.last_time_ms = p->last_frame_ms;
  out.uhf_rssi_dbm = -137.0;
  out.sband_rssi_dbm = p->last_rssi_dbm;
  return true;
}

void SbandTask::stats_line(uint64_t now) {
  const drivers::Sx1280Counters& c = radio_.counters();
  LineWriter<512> w;
  w.str("SBAND").kv("node", node_).kv("leader", leader_).kv("cycles", stats_.cycles);
  w.kv("sched_tx", stats_.schedules_sent).kv("sched_rx", stats_.schedules_heard);
  w.kv("ranges", stats_.master_results).kv("range_fail", stats_.master_failures);
  w.kv("slave_ok", stats_.slave_responses).kv("slave_to", stats_.slave_timeouts).kv("missed", stats_.slots_missed);
  w.kv("rx", stats_.frames_rx).kv("rej", stats_.frames_rejected).kv("tx", stats_.frames_tx);
  w.kv("tx_fail", stats_.tx_failures).kv("acks", stats_.acks_sent).kv("states", stats_.states_sent);
  w.kv("resends", stats_.resends).kv("relays", stats_.relays_forwarded).kv("radio_err", stats_.radio_errors);
  w.kv("busy_to", c.busy_timeouts);
  w.kv("bulk_ok", stats_.bulk_complete).kv("bulk_fail", stats_.bulk_failed).kv("bulk_rx", stats_.bulk_received);
  w.kv("xcal_tx", stats_.calibrations_sent).kv("xcal_rx", stats_.calibrations_heard);
  // Rejections by reason, only the ones that happened: rej_<reason>=n.
  for (size_t i = 0; i < comms::kCrosslinkRejectCount; ++i) {
    if (stats_.rejected_by_reason[i] == 0) continue;
    w.str(" rej_").str(comms::to_string(static_cast<comms::CrosslinkReject>(i))).str("=");
    w.u64(stats_.rejected_by_reason[i]);
  }
  w.kv("t_ms", now / 1000);
  console_.line(w);
}

}  // namespace swarmsat::tasks
