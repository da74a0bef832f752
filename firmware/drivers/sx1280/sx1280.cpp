#include "firmware/drivers/sx1280/sx1280.hpp"

#include <algorithm>
#include <iterator>

#include "firmware/drivers/sx1280/sx1280_regs.hpp"

namespace swarmsat::drivers {

namespace reg = sx1280_reg;

namespace {

constexpr int kMaxDelayRetries = 4;      // delay_us: waits that end early are redone
constexpr size_t kRangingLegBound = 16;  // payload bytes assumed per ranging leg for the deadline

// Semtech AN1200.29 Rx/Tx delay calibration (hardware-facts §1.7; RL's default
// table, the same numbers commented in MH): rows 406.25 / 812.5 / 1625 kHz,
// columns SF5..SF10.
constexpr uint16_t kAn1200_29[3][6] = {
    {10299, 10271, 10244, 10242, 10230, 10246},
    {11486, 11474, 11453, 11426, 11417, 11401},
    {13308, 13493, 13528, 13515, 13430, 13376},
};

// Row of the calibration table; -1 for a bandwidth ranging does not use.
int ranging_bw_index(Sx1280Bandwidth bw) {
  switch (bw) {
    case Sx1280Bandwidth::bw406:
      return 0;
    case Sx1280Bandwidth::bw812:
      return 1;
    case Sx1280Bandwidth::bw1625:
      return 2;
    case Sx1280Bandwidth::bw203:
      break;
  }
  return -1;
}

// Preamble length = mant * 2^exp (mant and exp 1..15: hardware-facts §1.4,
// as RadioLib encodes it), smallest exponent.
bool encode_preamble(uint16_t symbols, uint8_t& code) {
  for (uint8_t e = 1; e < 16; ++e) {
    const uint32_t unit = uint32_t{1} << e;
    if (symbols % unit != 0) break;
    const uint32_t m = symbols / unit;
    if (m >= 1 && m <= 15) {
      code = static_cast<uint8_t>((e << 4) | m);
      return true;
    }
  }
  return false;
}

bool common_valid(uint32_t freq, uint8_t cr, uint16_t preamble, int power) {
  uint8_t code = 0;
  return freq >= 2400000000u && freq <= 2500000000u && cr >= 1 && cr <= 4 && preamble <= 960 &&
         encode_preamble(preamble, code) && power >= -18 && power <= 13;
}

int64_t div_round(int64_t num, int64_t den) {
  return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
}

}  // namespace

// --- conversions -------------------------------------------------------------

uint32_t Sx1280::rf_from_hz(uint32_t hz) {
  return static_cast<uint32_t>(((uint64_t{hz} << 18) + reg::kCrystalHz / 2) / reg::kCrystalHz);
}

int32_t Sx1280::sign_extend24(uint32_t v) {
  v &= 0xFFFFFFu;
  return (v & 0x800000u) ? static_cast<int32_t>(v) - 0x1000000 : static_cast<int32_t>(v);
}

int32_t Sx1280::raw_to_mm(int32_t raw, Sx1280Bandwidth bw) {
  // metres = raw * 150 / (2^12 * BW[MHz]) = raw * 36621.09375 / BW[Hz]
  //       -> millimetres = raw * 146484375 / (4 * BW[Hz]).
  const int64_t den = int64_t{4} * sx1280_bandwidth_hz(bw);
  if (den == 0) return 0;
  return static_cast<int32_t>(div_round(int64_t{raw} * 146484375, den));
}

int32_t Sx1280::freq_error_hz(uint32_t fei_raw20, Sx1280Bandwidth bw) {
  int64_t v = fei_raw20 & 0xFFFFF;
  if (v & 0x80000) v -= 0x100000;
  // SEM: 1.55 * v / (1600 / BW[kHz]) = v * 155 * BW[Hz] / 160e6.
  return static_cast<int32_t>(div_round(v * 155 * sx1280_bandwidth_hz(bw), 160000000));
}

uint32_t Sx1280::time_on_air_us(uint8_t sf, Sx1280Bandwidth bw, uint8_t cr, uint16_t preamble, bool crc,
                                size_t payload_len) {
  const uint64_t bw_hz = sx1280_bandwidth_hz(bw);
  if (bw_hz == 0 || sf < 5 || sf > 12 || cr < 1 || cr > 4 || payload_len > 255) return 0;
  const int32_t s = sf;
  const int32_t pl = static_cast<int32_t>(payload_len);
  uint64_t quarters = 0;  // the packet in quarter symbols
  if (sf >= 7) {
    const int32_t de = sf >= 11 ? 1 : 0;  // SF11/12: 4 (SF - 2), inherent on the SX1280
    const int32_t num = 8 * pl - 4 * s + 28 + (crc ? 16 : 0);
    const int32_t den = 4 * (s - 2 * de);
    const int32_t blocks = num > 0 ? (num + den - 1) / den : 0;
    quarters = 4u * preamble + 17u + 4u * (8u + static_cast<uint32_t>(blocks) * (cr + 4u));
  } else {
    const int32_t num = 8 * pl + (crc ? 16 : 0) - 4 * s + 20;  // explicit header
    const int32_t den = 4 * s;
    const int32_t blocks = num > 0 ? (num + den - 1) / den : 0;
    quarters = 4u * preamble + 25u + 4u * (8u + static_cast<uint32_t>(blocks) * (cr + 4u));
  }
  const uint64_t num_us = quarters * (uint64_t{1} << sf) * 1000000u;
  return static_cast<uint32_t>((num_us + 2 * bw_hz) / (4 * bw_hz));
}

bool Sx1280::config_valid(const Sx1280LoraConfig& c) {
  return common_valid(c.frequency_hz, c.coding_rate, c.preamble_symbols, c.power_dbm) &&
         c.spreading_factor >= 5 && c.spreading_factor <= 12 && sx1280_bandwidth_hz(c.bandwidth) != 0 &&
         (c.ramp_code & 0x1F) == 0;
}

bool Sx1280::ranging_config_valid(const Sx1280RangingConfig& rc) {
  return common_valid(rc.frequency_hz, rc.coding_rate, rc.preamble_symbols, rc.power_dbm) &&
         rc.spreading_factor >= 5 && rc.spreading_factor <= 10 && ranging_bw_index(rc.bandwidth) >= 0 &&
         (rc.address_bits == 8 || rc.address_bits == 16 || rc.address_bits == 24 || rc.address_bits == 32);
}

// --- calibration ---------------------------------------------------------------

uint16_t Sx1280::an1200_29_calibration(uint8_t sf, Sx1280Bandwidth bw) {
  const int row = ranging_bw_index(bw);
  if (row < 0 || sf < 5 || sf > 10) return 0;
  return kAn1200_29[row][sf - 5];
}

Status Sx1280::set_calibration_override(uint8_t sf, Sx1280Bandwidth bw, uint16_t value) {
  const int row = ranging_bw_index(bw);
  if (row < 0 || sf < 5 || sf > 10) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  overrides_[row][sf - 5] = value;
  return Status::ok;
}

void Sx1280::clear_calibration_overrides() {
  for (auto& row : overrides_) std::fill(std::begin(row), std::end(row), uint16_t{0});
}

uint16_t Sx1280::calibration(uint8_t sf, Sx1280Bandwidth bw) const {
  const int row = ranging_bw_index(bw);
  if (row < 0 || sf < 5 || sf > 10) return 0;
  const uint16_t o = overrides_[row][sf - 5];
  return o != 0 ? o : kAn1200_29[row][sf - 5];
}

// --- transport -------------------------------------------------------------------

Status Sx1280::wait_busy(uint32_t timeout_us) {
  const Status s = busy_.wait_level(false, timeout_us);
  if (s == Status::timeout) ++counters_.busy_timeouts;
  return s;
}

// A bounded sleep: a wait on the NRESET line (driven to `reset_level`) for
// the other level, which times out after `us`; an early return is redone.
Status Sx1280::delay_us(uint32_t us, bool reset_level) {
  const uint64_t until = clock_.now_us() + us;
  for (int i = 0; i < kMaxDelayRetries; ++i) {
    const uint64_t now = clock_.now_us();
    if (now >= until) return Status::ok;
    const Status s = reset_.wait_level(!reset_level, static_cast<uint32_t>(until - now));
    if (s != Status::ok && s != Status::timeout) return s;
  }
  return clock_.now_us() >= until ? Status::ok : Status::timeout;
}

Status Sx1280::wake() {
  // The falling NSS edge wakes the chip; what is clocked is not executed.
  uint8_t nop[1] = {reg::kGetStatus};
  Status s = spi_.transfer(nop, nop, 1);
  if (s != Status::ok) {
    ++counters_.spi_errors;
    return s;
  }
  if ((s = wait_busy(kWakeTimeoutUs)) != Status::ok) return s;
  asleep_ = false;
  ++counters_.wakeups;
  if (state_ == Sx1280State::sleep) state_ = Sx1280State::standby;
  return Status::ok;
}

// Every transaction: wake if asleep, then the transfer in place in `buf_`
// once BUSY is low (bounded; one request on the simulator bus); the status
// byte reports the previous command.
Status Sx1280::transact(const uint8_t* tx, uint8_t* rx, size_t len) {
  if (batch_open_) {
    if (len > kBatchBytes) return Status::invalid_argument;
    if ((batch_count_ == kBatchMax || len > kBatchBytes - batch_used_)) {
      const Status f = flush_batch();
      if (f != Status::ok) return f;
    }
    for (size_t i = 0; i < len; ++i) batch_bytes_[batch_used_ + i] = tx[i];
    Queued& q = batch_[batch_count_++];
    q = Queued{static_cast<uint16_t>(batch_used_), static_cast<uint16_t>(len), nullptr, 0, 0};
    batch_used_ += len;
    return Status::ok;
  }
  Status s = Status::ok;
  if (asleep_ && (s = wake()) != Status::ok) return s;
  if ((s = spi_.transfer_when(busy_, false, kBusyTimeoutUs, tx, rx, len)) != Status::ok) {
    ++(s == Status::timeout ? counters_.busy_timeouts : counters_.spi_errors);
    return s;
  }
  return check_status(rx[0]);
}

// A queued read: its answer bytes [off, off + n) go to `out` at the flush.
Status Sx1280::queue(size_t len, uint8_t* out, size_t off, size_t n) {
  const Status s = transact(buf_, buf_, len);
  if (s != Status::ok) return s;
  Queued& q = batch_[batch_count_ - 1];
  q.out = out;
  q.out_off = static_cast<uint16_t>(off);
  q.out_n = static_cast<uint16_t>(n);
  return s;
}

void Sx1280::begin_batch() {
  batch_open_ = true;
  batch_count_ = batch_used_ = 0;
}

Status Sx1280::end_batch(Status s) {
  if (s == Status::ok) s = flush_batch();
  batch_open_ = false;
  batch_count_ = batch_used_ = 0;
  return s;
}

// The queued transactions as one transfer_each_when, in place; then each
// answer as transact() checks one, up to the first failure.
Status Sx1280::flush_batch() {
  const size_t n = batch_count_;
  batch_count_ = batch_used_ = 0;  // the queue is empty whatever happens
  if (n == 0) return Status::ok;
  Status s = Status::ok;
  if (asleep_ && (s = wake()) != Status::ok) return s;
  for (size_t i = 0; i < n; ++i) batch_tx_[i] = {batch_bytes_ + batch_[i].off, batch_bytes_ + batch_[i].off, batch_[i].len};
  size_t done = 0;
  const Status xfer = spi_.transfer_each_when(busy_, false, kBusyTimeoutUs, batch_tx_, n, done);
  for (size_t i = 0; i < done && i < n; ++i) {
    const Queued& q = batch_[i];
    if ((s = check_status(batch_bytes_[q.off])) != Status::ok) return s;
    for (size_t k = 0; q.out && k < q.out_n; ++k) q.out[k] = batch_bytes_[q.off + q.out_off + k];
  }
  if (xfer != Status::ok) ++(xfer == Status::timeout ? counters_.busy_timeouts : counters_.spi_errors);
  return xfer;
}

// The status byte of an answer: the previous command's outcome.
Status Sx1280::check_status(uint8_t st) {
  if (st == 0x00 || st == 0xFF) {
    ++counters_.bad_status;
    return Status::io_error;
  }
  last_status_ = st;
  const uint8_t cmd = (st >> reg::kStatusCmdShift) & 0x07;
  if (cmd == reg::kCmdProcessingError || cmd == reg::kCmdExecFailure) ++counters_.command_errors;
  return Status::ok;
}

Status Sx1280::command(uint8_t op, const uint8_t* params, size_t n) {
  if (n > sizeof(buf_) - 1) return Status::invalid_argument;
  buf_[0] = op;
  for (size_t i = 0; i < n; ++i) buf_[1 + i] = params[i];
  return transact(buf_, buf_, n + 1);
}

Status Sx1280::read_command(uint8_t op, uint8_t* out, size_t n) {
  if (n > sizeof(buf_) - 2) return Status::invalid_argument;
  for (size_t i = 0; i < n + 2; ++i) buf_[i] = 0;
  buf_[0] = op;
  if (batch_open_) return queue(n + 2, out, 2, n);
  const Status s = transact(buf_, buf_, n + 2);
  if (s != Status::ok) return s;
  for (size_t i = 0; i < n; ++i) out[i] = buf_[2 + i];
  return s;
}

Status Sx1280::write_regs(uint16_t addr, const uint8_t* data, size_t n) {
  if (n > sizeof(buf_) - 3) return Status::invalid_argument;
  buf_[0] = reg::kWriteRegister;
  buf_[1] = static_cast<uint8_t>(addr >> 8);
  buf_[2] = static_cast<uint8_t>(addr);
  for (size_t i = 0; i < n; ++i) buf_[3 + i] = data[i];
  return transact(buf_, buf_, n + 3);
}

Status Sx1280::read_regs(uint16_t addr, uint8_t* out, size_t n) {
  if (n > sizeof(buf_) - 4) return Status::invalid_argument;
  for (size_t i = 0; i < n + 4; ++i) buf_[i] = 0;
  buf_[0] = reg::kReadRegister;
  buf_[1] = static_cast<uint8_t>(addr >> 8);
  buf_[2] = static_cast<uint8_t>(addr);
  if (batch_open_) return queue(n + 4, out, 4, n);
  const Status s = transact(buf_, buf_, n + 4);
  if (s != Status::ok) return s;
  for (size_t i = 0; i < n; ++i) out[i] = buf_[4 + i];
  return s;
}

Status Sx1280::set_irq(uint16_t mask, uint16_t dio1) {
  const uint8_t p[8] = {static_cast<uint8_t>(mask >> 8),
                        static_cast<uint8_t>(mask),
                        static_cast<uint8_t>(dio1 >> 8),
                        static_cast<uint8_t>(dio1),
                        0,
                        0,
                        0,
                        0};
  return command(reg::kSetDioIrqParams, p, 8);
}

Status Sx1280::clear_irq() {
  const uint8_t p[2] = {0xFF, 0xFF};
  return command(reg::kClrIrqStatus, p, 2);
}

Result<uint16_t> Sx1280::irq_status() {
  uint8_t d[2] = {0, 0};
  const Status s = read_command(reg::kGetIrqStatus, d, 2);
  if (s != Status::ok) return s;
  return static_cast<uint16_t>((d[0] << 8) | d[1]);
}

// SetTx / SetRx with a timeout in the coarsest step that still resolves it:
// 15.625 us up to ~1 s, then 1 ms up to ~65 s, then 4 ms (capped at ~262 s).
Status Sx1280::set_timeout_cmd(uint8_t op, uint32_t timeout_us, bool continuous) {
  uint8_t base = reg::kPeriodBase15us625;
  uint32_t count = 0;
  if (continuous) {
    count = reg::kRxContinuous;
  } else if (timeout_us > 0) {
    const uint64_t fine = (uint64_t{timeout_us} * 64 + 999) / 1000;  // 15.625 us steps
    if (fine <= 0xFFFE) {
      count = static_cast<uint32_t>(fine);
    } else if ((uint64_t{timeout_us} + 999) / 1000 <= 0xFFFE) {  // 64-bit: no wrap near 2^32 us
      base = reg::kPeriodBase1ms;
      count = static_cast<uint32_t>((uint64_t{timeout_us} + 999) / 1000);
    } else {
      base = reg::kPeriodBase4ms;
      const uint64_t c = (uint64_t{timeout_us} + 3999) / 4000;
      count = c <= 0xFFFE ? static_cast<uint32_t>(c) : 0xFFFE;
    }
  }
  const uint8_t p[3] = {base, static_cast<uint8_t>(count >> 8), static_cast<uint8_t>(count)};
  return command(op, p, 3);
}

// SetPacketParams (LoRa / ranging): preamble, explicit header, payload
// length, CRC, IQ.
Status Sx1280::packet_params(uint16_t preamble, uint8_t payload, bool crc, bool invert_iq) {
  uint8_t pre = 0;
  (void)encode_preamble(preamble, pre);  // validated by the caller
  const uint8_t p[7] = {pre,
                        reg::kHeaderExplicit,
                        payload,
                        static_cast<uint8_t>(crc ? reg::kCrcOn : 0),
                        static_cast<uint8_t>(invert_iq ? reg::kIqInverted : reg::kIqStandard),
                        0,
                        0};
  return command(reg::kSetPacketParams, p, 7);
}

// Packet type, carrier, buffer bases, modulation (+ the 0x0925 tweak),
// packet parameters and TX power, from STDBY_RC. Stops at the first error.
Status Sx1280::modem(uint8_t type, uint8_t sf, Sx1280Bandwidth bw, uint8_t cr, uint16_t preamble,
                     uint8_t payload, bool crc, bool invert_iq, uint32_t freq, int8_t power) {
  const uint32_t rf = rf_from_hz(freq);
  const uint8_t rf_p[3] = {static_cast<uint8_t>(rf >> 16), static_cast<uint8_t>(rf >> 8),
                           static_cast<uint8_t>(rf)};
  const uint8_t base_p[2] = {0x00, 0x00};
  const uint8_t mod_p[3] = {static_cast<uint8_t>(sf << 4), static_cast<uint8_t>(bw), cr};
  const uint8_t tx_p[2] = {static_cast<uint8_t>(power + 18), cfg_.ramp_code};
  Status s = command1(reg::kSetStandby, reg::kStandbyRc);
  if (s == Status::ok) s = command1(reg::kSetPacketType, type);
  if (s == Status::ok) s = command(reg::kSetRfFrequency, rf_p, 3);
  if (s == Status::ok) s = command(reg::kSetBufferBaseAddress, base_p, 2);
  if (s == Status::ok) s = command(reg::kSetModulationParams, mod_p, 3);
  if (s == Status::ok) s = write_reg(reg::kRegSfTweak, reg::sf_tweak(sf));
  if (s == Status::ok) s = packet_params(preamble, payload, crc, invert_iq);
  if (s == Status::ok) s = command(reg::kSetTxParams, tx_p, 2);
  return s;
}

bool Sx1280::ready(bool count) {
  if (state_ != Sx1280State::off) return true;
  if (count) ++counters_.not_ready;
  return false;
}

// --- init / configuration -----------------------------------------------------

Status Sx1280::init(const Sx1280LoraConfig& cfg) {
  state_ = Sx1280State::off;
  asleep_ = false;
  if (!config_valid(cfg)) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  Status s = reset_.configure(hal::PinMode::output, hal::Edge::none);
  if (s != Status::ok) return s;
  if ((s = busy_.configure(hal::PinMode::input, hal::Edge::none)) != Status::ok) return s;
  if ((s = dio1_.configure(hal::PinMode::input, hal::Edge::rising)) != Status::ok) return s;
  reset_.write(false);
  if ((s = delay_us(kResetLowUs, false)) != Status::ok) return s;
  reset_.write(true);
  if ((s = wait_busy(kBootTimeoutUs)) != Status::ok) return s;

  uint8_t st[1] = {reg::kGetStatus};
  if ((s = transact(st, st, 1)) != Status::ok) return s == Status::io_error ? Status::no_device : s;
  const uint8_t mode = last_status_ >> reg::kStatusModeShift;
  if (mode < reg::kModeStdbyRc || mode > reg::kModeTx) {
    ++counters_.mode_errors;
    return Status::no_device;
  }
  uint8_t version[6] = {};
  if ((s = read_regs(reg::kRegVersionString, version, 6)) != Status::ok) return s;
  static constexpr char kChip[6] = {'S', 'X', '1', '2', '8', '0'};
  for (int i = 0; i < 6; ++i) {
    if (version[i] != static_cast<uint8_t>(kChip[i])) {
      ++counters_.version_mismatches;
      return Status::no_device;
    }
  }
  if ((s = command1(reg::kSetStandby, reg::kStandbyRc)) != Status::ok) return s;
  if (cfg.dcdc && (s = command1(reg::kSetRegulatorMode, reg::kRegulatorDcDc)) != Status::ok) return s;
  state_ = Sx1280State::standby;  // the chip answers; configure() leaves it in standby
  s = configure(cfg);
  if (s != Status::ok) state_ = Sx1280State::off;
  return s;
}

Status Sx1280::configure(const Sx1280LoraConfig& cfg) {
  if (!ready()) return Status::no_device;
  if (!config_valid(cfg)) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  const uint32_t errors = counters_.command_errors;
  const Sx1280LoraConfig old = cfg_;
  cfg_ = cfg;  // modem() reads the ramp from it
  // Two batches: the read-modify-write of the FEC register splits them.
  begin_batch();
  Status s = modem(reg::kPacketTypeLora, cfg.spreading_factor, cfg.bandwidth, cfg.coding_rate,
                   cfg.preamble_symbols, 255, cfg.crc, cfg.invert_iq, cfg.frequency_hz, cfg.power_dbm);
  uint8_t fec = 0;
  if (s == Status::ok) s = read_regs(reg::kRegFreqErrorCorrection, &fec, 1);
  s = end_batch(s);
  begin_batch();
  if (s == Status::ok) s = write_reg(reg::kRegFreqErrorCorrection, static_cast<uint8_t>(fec | 0x01));
  uint8_t type = 0;
  if (s == Status::ok) s = read_command(reg::kGetPacketType, &type, 1);  // also reports the last command
  s = end_batch(s);
  state_ = Sx1280State::standby;
  if (s != Status::ok) {
    cfg_ = old;
    return s;
  }
  if (type != reg::kPacketTypeLora || counters_.command_errors != errors) {
    ++counters_.mode_errors;
    cfg_ = old;
    return Status::io_error;
  }
  return Status::ok;
}

Status Sx1280::standby() {
  if (!ready()) return Status::no_device;
  // Mid-exchange the chip is in ranging mode: back to the LoRa setting.
  if (state_ == Sx1280State::ranging_master || state_ == Sx1280State::ranging_slave) return abort_ranging();
  state_ = Sx1280State::standby;
  return command1(reg::kSetStandby, reg::kStandbyRc);
}

Status Sx1280::sleep() {
  if (!ready()) return Status::no_device;
  if (asleep_) return Status::ok;
  if (state_ == Sx1280State::ranging_master || state_ == Sx1280State::ranging_slave) {
    const Status r = abort_ranging();  // sleep keeps the configuration: make it the LoRa one
    if (r != Status::ok) return r;
  }
  const Status s = command1(reg::kSetSleep, reg::kSleepKeepDataRam);
  if (s != Status::ok) return s;
  asleep_ = true;
  state_ = Sx1280State::sleep;
  return s;
}

// --- TX --------------------------------------------------------------------

Result<uint32_t> Sx1280::start_tx(const uint8_t* data, size_t len) {
  if (!ready()) return Status::no_device;
  if (in_flight()) {
    ++counters_.tx_busy;
    return Status::busy;
  }
  if (data == nullptr || len == 0 || len > 255) {
    ++counters_.bad_length;
    return Status::invalid_argument;
  }
  begin_batch();
  Status s = command1(reg::kSetStandby, reg::kStandbyRc);  // also ends a reception
  state_ = Sx1280State::standby;
  if (s == Status::ok) {
    buf_[0] = reg::kWriteBuffer;
    buf_[1] = 0x00;  // = TX base address
    for (size_t i = 0; i < len; ++i) buf_[2 + i] = data[i];
    s = transact(buf_, buf_, len + 2);
  }
  if (s == Status::ok)
    s = packet_params(cfg_.preamble_symbols, static_cast<uint8_t>(len), cfg_.crc, cfg_.invert_iq);
  if (s == Status::ok)
    s = set_irq(reg::kIrqTxDone | reg::kIrqRxTxTimeout, reg::kIrqTxDone | reg::kIrqRxTxTimeout);
  if (s == Status::ok) s = clear_irq();
  if (s == Status::ok) s = set_timeout_cmd(reg::kSetTx, 0, false);  // the driver keeps the deadline
  s = end_batch(s);
  if (s != Status::ok) {
    (void)command1(reg::kSetStandby, reg::kStandbyRc);
    return s;
  }
  const uint32_t toa = time_on_air_us(cfg_.spreading_factor, cfg_.bandwidth, cfg_.coding_rate,
                                      cfg_.preamble_symbols, cfg_.crc, len);
  const uint32_t margin = toa / 8 > cfg_.tx_margin_us ? toa / 8 : cfg_.tx_margin_us;
  deadline_us_ = clock_.now_us() + toa + margin;
  state_ = Sx1280State::tx;
  ++counters_.tx_started;
  return toa;
}

Status Sx1280::finish_tx() {
  if (state_ != Sx1280State::tx) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  const Result<uint16_t> irq = irq_status();
  if (irq.ok() && (irq.value() & reg::kIrqTxDone)) {
    state_ = Sx1280State::standby;  // the chip is in STDBY_RC after TxDone
    const Status s = clear_irq();
    if (s == Status::ok) ++counters_.tx_done;
    return s;
  }
  const bool chip_timeout = irq.ok() && (irq.value() & reg::kIrqRxTxTimeout);
  if (irq.ok() && !chip_timeout && clock_.now_us() < deadline_us_) {
    ++counters_.tx_early_wakes;
    return Status::busy;
  }
  if (irq.ok()) ++counters_.tx_timeouts;
  state_ = Sx1280State::standby;
  (void)command1(reg::kSetStandby, reg::kStandbyRc);
  (void)clear_irq();
  return irq.ok() ? Status::timeout : irq.status();
}

// --- RX --------------------------------------------------------------------

Status Sx1280::start_rx(uint32_t timeout_us) {
  if (!ready()) return Status::no_device;
  if (in_flight()) {
    ++counters_.tx_busy;
    return Status::busy;
  }
  constexpr uint16_t kMask = reg::kIrqRxDone | reg::kIrqCrcError | reg::kIrqHeaderValid |
                             reg::kIrqHeaderError | reg::kIrqRxTxTimeout;
  begin_batch();
  Status s = command1(reg::kSetStandby, reg::kStandbyRc);
  state_ = Sx1280State::standby;
  if (s == Status::ok) s = packet_params(cfg_.preamble_symbols, 255, cfg_.crc, cfg_.invert_iq);
  if (s == Status::ok) s = set_irq(kMask, reg::kIrqRxDone | reg::kIrqRxTxTimeout);
  if (s == Status::ok) s = clear_irq();
  if (s == Status::ok) s = set_timeout_cmd(reg::kSetRx, timeout_us, timeout_us == 0);
  s = end_batch(s);
  if (s != Status::ok) {
    (void)command1(reg::kSetStandby, reg::kStandbyRc);
    return s;
  }
  const uint32_t longest = time_on_air_us(cfg_.spreading_factor, cfg_.bandwidth, cfg_.coding_rate,
                                          cfg_.preamble_symbols, cfg_.crc, 255);
  deadline_us_ = timeout_us ? clock_.now_us() + timeout_us + longest + cfg_.tx_margin_us : 0;
  state_ = timeout_us ? Sx1280State::rx_single : Sx1280State::rx_continuous;
  ++counters_.rx_started;
  return Status::ok;
}

Result<Sx1280Packet> Sx1280::read_packet(uint8_t* buf, size_t cap) {
  if (state_ != Sx1280State::rx_single && state_ != Sx1280State::rx_continuous) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  const bool single = state_ == Sx1280State::rx_single;
  const Result<uint16_t> irq = irq_status();
  if (!irq.ok()) return irq.status();
  const uint16_t flags = irq.value();
  auto done = [&](Status result) -> Status {
    const Status c = clear_irq();
    if (single) state_ = Sx1280State::standby;  // STDBY_RC after RxDone / timeout
    return c == Status::ok ? result : c;
  };
  if (flags & reg::kIrqRxTxTimeout) {
    ++counters_.rx_timeouts;
    return done(Status::timeout);
  }
  if (!(flags & reg::kIrqRxDone)) {
    if (single && clock_.now_us() >= deadline_us_) {  // the chip never ended the window
      ++counters_.rx_timeouts;
      (void)command1(reg::kSetStandby, reg::kStandbyRc);
      return done(Status::timeout);
    }
    ++counters_.rx_not_ready;
    return Status::busy;
  }
  if (flags & reg::kIrqCrcError) {
    ++counters_.crc_errors;
    return done(Status::crc_error);
  }
  uint8_t bs[2] = {0, 0};
  Status s = read_command(reg::kGetRxBufferStatus, bs, 2);
  if (s != Status::ok) return s;
  const uint8_t length = bs[0], start = bs[1];
  if (buf == nullptr || length > cap) {
    ++counters_.rx_overflows;
    return done(Status::overflow);
  }
  for (size_t i = 0; i < size_t{length} + 3; ++i) buf_[i] = 0;
  buf_[0] = reg::kReadBuffer;
  buf_[1] = start;
  uint8_t ps[5] = {};
  uint8_t fei[3] = {};
  begin_batch();  // the payload, the packet status, the frequency error and the IRQ clear in one
  s = queue(size_t{length} + 3, buf, 3, length);
  if (s == Status::ok) s = read_command(reg::kGetPacketStatus, ps, 5);
  if (s == Status::ok) s = read_regs(reg::kRegFei, fei, 3);
  if (s == Status::ok) s = clear_irq();
  if ((s = end_batch(s)) != Status::ok) return s;
  if (single) state_ = Sx1280State::standby;  // as done() leaves it
  Sx1280Packet p;
  p.length = length;
  p.raw_rssi = ps[0];
  p.raw_snr = static_cast<int8_t>(ps[1]);
  p.rssi_dbm = -static_cast<float>(ps[0]) * 0.5f;
  p.snr_db = static_cast<float>(p.raw_snr) * 0.25f;
  p.freq_error_hz =
      freq_error_hz((uint32_t{fei[0]} << 16) | (uint32_t{fei[1]} << 8) | fei[2], cfg_.bandwidth);
  ++counters_.rx_packets;
  return p;
}

// --- ranging -----------------------------------------------------------------

Status Sx1280::start_ranging_master(const Sx1280RangingConfig& rc) { return start_ranging(rc, true, 0); }

Status Sx1280::start_ranging_slave(const Sx1280RangingConfig& rc, uint32_t timeout_us) {
  if (timeout_us == 0) {  // a slave always has a bounded window
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  return start_ranging(rc, false, timeout_us);
}

Status Sx1280::start_ranging(const Sx1280RangingConfig& rc, bool master, uint32_t timeout_us) {
  if (!ready()) return Status::no_device;
  if (in_flight()) {
    ++counters_.tx_busy;
    return Status::busy;
  }
  if (!ranging_config_valid(rc)) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  const uint32_t errors = counters_.command_errors;
  state_ = Sx1280State::standby;
  begin_batch();  // one batch for the master; the slave's address width read splits its sequence
  Status s = modem(reg::kPacketTypeRanging, rc.spreading_factor, rc.bandwidth, rc.coding_rate,
                   rc.preamble_symbols, 0, true, false, rc.frequency_hz, rc.power_dbm);
  const uint16_t cal = calibration(rc.spreading_factor, rc.bandwidth);
  const uint8_t cal_p[2] = {static_cast<uint8_t>(cal >> 8), static_cast<uint8_t>(cal)};
  const uint8_t addr[4] = {static_cast<uint8_t>(rc.address >> 24), static_cast<uint8_t>(rc.address >> 16),
                           static_cast<uint8_t>(rc.address >> 8), static_cast<uint8_t>(rc.address)};
  if (s == Status::ok) s = write_regs(reg::kRegRangingCalibration, cal_p, 2);
  if (master) {
    constexpr uint16_t kIrq = reg::kIrqMasterResultValid | reg::kIrqMasterTimeout | reg::kIrqRxTxTimeout;
    if (s == Status::ok) s = write_regs(reg::kRegRangingRequestAddr, addr, 4);
    if (s == Status::ok) s = set_irq(kIrq, kIrq);
    if (s == Status::ok) s = clear_irq();
    if (s == Status::ok) s = command1(reg::kSetRangingRole, reg::kRoleMaster);
    if (s == Status::ok) s = set_timeout_cmd(reg::kSetTx, 0, false);  // the chip's MasterTimeout ends it
  } else {
    constexpr uint16_t kIrq = reg::kIrqSlaveResponseDone | reg::kIrqSlaveRequestDiscard |
                              reg::kIrqSlaveRequestValid | reg::kIrqRxTxTimeout;
    constexpr uint16_t kDio1 =
        reg::kIrqSlaveResponseDone | reg::kIrqSlaveRequestDiscard | reg::kIrqRxTxTimeout;
    uint8_t width = 0;
    if (s == Status::ok) s = write_regs(reg::kRegRangingDeviceAddr, addr, 4);
    if (s == Status::ok) s = read_regs(reg::kRegRangingIdCheckLength, &width, 1);
    s = end_batch(s);
    begin_batch();
    const uint8_t code = static_cast<uint8_t>(rc.address_bits / 8 - 1);
    if (s == Status::ok)
      s = write_reg(reg::kRegRangingIdCheckLength, static_cast<uint8_t>((width & 0x3F) | (code << 6)));
    if (s == Status::ok) s = set_irq(kIrq, kDio1);
    if (s == Status::ok) s = clear_irq();
    if (s == Status::ok) s = command1(reg::kSetRangingRole, reg::kRoleSlave);
    if (s == Status::ok) s = set_timeout_cmd(reg::kSetRx, timeout_us, false);
  }
  if (s == Status::ok) {
    uint8_t probe[1] = {reg::kGetStatus};  // reports the last command's status
    s = transact(probe, probe, 1);
  }
  s = end_batch(s);
  if (s == Status::ok && counters_.command_errors != errors) {
    ++counters_.mode_errors;
    s = Status::io_error;
  }
  if (s != Status::ok) return fail_ranging(s);
  const uint32_t leg = time_on_air_us(rc.spreading_factor, rc.bandwidth, rc.coding_rate, rc.preamble_symbols,
                                      true, kRangingLegBound);
  deadline_us_ = clock_.now_us() + timeout_us + 2 * uint64_t{leg} + rc.margin_us;
  rcfg_ = rc;
  state_ = master ? Sx1280State::ranging_master : Sx1280State::ranging_slave;
  ++counters_.ranging_started;
  return Status::ok;
}

Status Sx1280::restore() {
  state_ = Sx1280State::standby;
  const Status s = configure(cfg_);
  if (s != Status::ok) ++counters_.restore_errors;
  return s;
}

Status Sx1280::fail_ranging(Status s) {
  (void)clear_irq();
  (void)restore();
  return s;
}

Result<Sx1280RangingResult> Sx1280::finish_ranging() {
  if (state_ != Sx1280State::ranging_master && state_ != Sx1280State::ranging_slave) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  const bool master = state_ == Sx1280State::ranging_master;
  const Result<uint16_t> irq = irq_status();
  if (!irq.ok()) return fail_ranging(irq.status());
  const uint16_t flags = irq.value();
  Sx1280RangingResult r;
  r.spreading_factor = rcfg_.spreading_factor;
  r.bandwidth = rcfg_.bandwidth;
  r.calibration = calibration(rcfg_.spreading_factor, rcfg_.bandwidth);

  if (master && (flags & reg::kIrqMasterResultValid)) {
    // SEM / RL / MH order: XOSC, freeze the results (0x097F bit 1), result
    // mux on raw, read 0x0961..0x0964, back to STDBY_RC.
    uint8_t v = 0;
    uint8_t res[4] = {};
    uint8_t fei[3] = {};
    // Three batches: each read-modify-write ends one.
    begin_batch();
    Status s = command1(reg::kSetStandby, reg::kStandbyXosc);
    if (s == Status::ok) s = read_regs(reg::kRegRangingFreeze, &v, 1);
    s = end_batch(s);
    begin_batch();
    if (s == Status::ok)
      s = write_reg(reg::kRegRangingFreeze, static_cast<uint8_t>(v | reg::kRangingFreezeBit));
    if (s == Status::ok) s = read_regs(reg::kRegRangingResultMux, &v, 1);
    s = end_batch(s);
    begin_batch();
    if (s == Status::ok)
      s = write_reg(reg::kRegRangingResultMux, static_cast<uint8_t>(v & reg::kResultMuxMask));
    if (s == Status::ok) s = read_regs(reg::kRegRangingResult, res, 4);
    if (s == Status::ok) s = read_regs(reg::kRegFei, fei, 3);
    if (s == Status::ok) s = command1(reg::kSetStandby, reg::kStandbyRc);
    if (s == Status::ok) s = clear_irq();
    s = end_batch(s);
    if (s != Status::ok) return fail_ranging(s);
    r.raw = sign_extend24((uint32_t{res[0]} << 16) | (uint32_t{res[1]} << 8) | res[2]);
    r.distance_mm = raw_to_mm(r.raw, r.bandwidth);
    r.rssi_dbm = -static_cast<float>(res[3]) * 0.5f;
    r.freq_error_hz = freq_error_hz((uint32_t{fei[0]} << 16) | (uint32_t{fei[1]} << 8) | fei[2], r.bandwidth);
    ++counters_.ranging_results;
    s = restore();
    if (s != Status::ok) return s;
    return r;
  }
  if (!master && (flags & reg::kIrqSlaveResponseDone)) {
    uint8_t rssi = 0;
    begin_batch();
    Status s = read_regs(reg::kRegRangingRssi, &rssi, 1);
    if (s == Status::ok) s = clear_irq();
    if ((s = end_batch(s)) != Status::ok) return fail_ranging(s);
    r.rssi_dbm = -static_cast<float>(rssi) * 0.5f;
    ++counters_.slave_responses;
    s = restore();
    if (s != Status::ok) return s;
    return r;
  }
  if (flags & (reg::kIrqMasterTimeout | reg::kIrqRxTxTimeout)) {
    ++counters_.ranging_timeouts;
    return fail_ranging(Status::timeout);
  }
  if (!master && (flags & reg::kIrqSlaveRequestDiscard)) {  // another address: keep listening
    ++counters_.slave_discards;
    const uint8_t p[2] = {static_cast<uint8_t>(reg::kIrqSlaveRequestDiscard >> 8),
                          static_cast<uint8_t>(reg::kIrqSlaveRequestDiscard)};
    const Status s = command(reg::kClrIrqStatus, p, 2);
    if (s != Status::ok) return fail_ranging(s);
  }
  if (clock_.now_us() < deadline_us_) {
    ++counters_.ranging_early_wakes;
    return Status::busy;
  }
  ++counters_.ranging_deadline_misses;
  (void)command1(reg::kSetStandby, reg::kStandbyRc);
  return fail_ranging(Status::timeout);
}

Status Sx1280::abort_ranging() {
  if (state_ != Sx1280State::ranging_master && state_ != Sx1280State::ranging_slave) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  (void)command1(reg::kSetStandby, reg::kStandbyRc);
  (void)clear_irq();
  return restore();
}

}  // namespace swarmsat::drivers
