#include "firmware/drivers/sx1276/sx1276.hpp"

#include "firmware/drivers/sx1276/sx1276_regs.hpp"

namespace swarmsat::drivers {

namespace reg = sx1276_reg;

namespace {

constexpr uint32_t kResetLowUs = 100;     // datasheet §7.2.2: > 100 us low
constexpr uint32_t kResetBootUs = 5000;   // then >= 5 ms before the first access
constexpr int kMaxDelayRetries = 4;       // delay_us: waits that end early are redone
constexpr int kMaxTxPolls = 3;            // poll_tx_done: bounded re-waits

struct PaSetting {
  uint8_t pa_config;
  uint8_t pa_dac;
  uint8_t ocp;
};

bool power_valid(Sx1276PaOutput out, int dbm) {
  return out == Sx1276PaOutput::pa_boost ? (dbm >= 2 && dbm <= 20) : (dbm >= 0 && dbm <= 15);
}

// RegPaConfig: PA_BOOST Pout = 17 - (15 - OutputPower) = 2 + OP, or with
// RegPaDac = 0x87 (the +20 dBm setting) Pout = 5 + OP. RFO with MaxPower 7
// (Pmax = 10.8 + 0.6 * 7 = 15 dBm): Pout = Pmax - (15 - OP) = OP.
PaSetting pa_setting(Sx1276PaOutput out, int dbm) {
  const uint8_t max_power = 7u << reg::kPaMaxPowerShift;
  if (out == Sx1276PaOutput::rfo)
    return {static_cast<uint8_t>(max_power | dbm), reg::kPaDacDefault, reg::kOcpOn | 11};  // 100 mA
  if (dbm > 17)
    return {static_cast<uint8_t>(reg::kPaSelectBoost | max_power | (dbm - 5)), reg::kPaDacBoost20dBm,
            reg::kOcpOn | 17};  // 140 mA: +20 dBm draws about 120 mA
  return {static_cast<uint8_t>(reg::kPaSelectBoost | max_power | (dbm - 2)), reg::kPaDacDefault,
          reg::kOcpOn | 11};
}

bool ldro_for(const Sx1276Config& c) {
  switch (c.ldro) {
    case Sx1276Ldro::on: return true;
    case Sx1276Ldro::off: return false;
    case Sx1276Ldro::automatic: break;
  }
  return comms::lora_ldro_required(c.spreading_factor, c.bandwidth);
}

uint8_t modem_config1(const Sx1276Config& c) {
  return static_cast<uint8_t>((static_cast<uint8_t>(c.bandwidth) << reg::kMc1BwShift) |
                              (c.coding_rate << reg::kMc1CrShift));  // explicit header
}
uint8_t modem_config2(const Sx1276Config& c, uint16_t symbol_timeout) {
  return static_cast<uint8_t>((c.spreading_factor << reg::kMc2SfShift) |
                              (c.crc ? reg::kMc2RxPayloadCrcOn : 0) |
                              ((symbol_timeout >> 8) & reg::kMc2SymbTimeoutMsbMask));
}

constexpr uint16_t kDefaultSymbolTimeout = 0x64;  // the chip's reset value

}  // namespace

// --- conversions -------------------------------------------------------------

uint32_t Sx1276::frf_from_hz(uint32_t hz) {
  // Frf = f * 2^19 / Fxtal, rounded to the nearest step (61.035 Hz).
  return static_cast<uint32_t>(((uint64_t{hz} << 19) + reg::kCrystalHz / 2) / reg::kCrystalHz);
}

int32_t Sx1276::freq_error_hz(uint32_t fei_raw20, comms::LoraBandwidth bw) {
  int64_t v = fei_raw20 & 0xFFFFF;
  if (v & 0x80000) v -= 0x100000;  // 20-bit two's complement
  // FreqError * 2^24 / Fxtal * BW / 500 kHz, with BW = 500 kHz / d:
  // v * 2^24 / (32e6 * d) = v * 524288 / (1e6 * d), rounded to nearest.
  const int64_t den = int64_t{1000000} * comms::lora_bandwidth_divider(bw);
  if (den == 0) return 0;
  const int64_t num = v * 524288;
  return static_cast<int32_t>(num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den));
}

float Sx1276::packet_rssi_dbm(uint8_t pkt_rssi, int8_t pkt_snr, uint32_t frequency_hz) {
  const int offset = frequency_hz > reg::kMidBandThresholdHz ? reg::kRssiOffsetHf : reg::kRssiOffsetLf;
  float rssi = static_cast<float>(offset + pkt_rssi);
  if (pkt_snr < 0) rssi += static_cast<float>(pkt_snr) * 0.25f;  // below the noise floor
  return rssi;
}

bool Sx1276::config_valid(const Sx1276Config& c) {
  return c.frequency_hz >= 137000000u && c.frequency_hz <= 1020000000u &&
         c.spreading_factor >= 7 && c.spreading_factor <= 12 && c.coding_rate >= 1 &&
         c.coding_rate <= 4 && comms::lora_bandwidth_divider(c.bandwidth) != 0 &&
         c.preamble_symbols >= 6 && power_valid(c.pa_output, c.power_dbm);
}

comms::LoraAirtimeParams Sx1276::airtime_params() const {
  comms::LoraAirtimeParams p;
  p.spreading_factor = cfg_.spreading_factor;
  p.bandwidth = cfg_.bandwidth;
  p.coding_rate = cfg_.coding_rate;
  p.preamble_symbols = cfg_.preamble_symbols;
  p.explicit_header = true;
  p.crc = cfg_.crc;
  p.low_data_rate_optimize = ldro_;
  return p;
}

// --- SPI -------------------------------------------------------------------

Status Sx1276::count_spi(Status s) {
  if (s != Status::ok) ++counters_.spi_errors;
  return s;
}

Status Sx1276::write_reg(uint8_t addr, uint8_t value) {
  const uint8_t tx[2] = {static_cast<uint8_t>(addr | reg::kWrite), value};
  return count_spi(spi_.transfer(tx, nullptr, 2));
}

Status Sx1276::read_reg(uint8_t addr, uint8_t& value) {
  const uint8_t tx[2] = {static_cast<uint8_t>(addr & 0x7F), 0};
  uint8_t rx[2] = {0, 0};
  const Status s = count_spi(spi_.transfer(tx, rx, 2));
  value = rx[1];
  return s;
}

Status Sx1276::write_burst(uint8_t addr, const uint8_t* data, size_t len) {
  if (len > sizeof(buf_) - 1) return Status::invalid_argument;
  buf_[0] = static_cast<uint8_t>(addr | reg::kWrite);
  for (size_t i = 0; i < len; ++i) buf_[1 + i] = data[i];
  return count_spi(spi_.transfer(buf_, nullptr, len + 1));
}

Status Sx1276::read_burst(uint8_t addr, uint8_t* data, size_t len) {
  if (len > sizeof(buf_) - 1) return Status::invalid_argument;
  for (size_t i = 0; i < len + 1; ++i) buf_[i] = 0;
  buf_[0] = static_cast<uint8_t>(addr & 0x7F);
  const Status s = count_spi(spi_.transfer(buf_, buf_, len + 1));
  if (s != Status::ok) return s;
  for (size_t i = 0; i < len; ++i) data[i] = buf_[1 + i];
  return s;
}

Status Sx1276::set_mode(uint8_t mode) {
  return write_reg(reg::kOpMode, static_cast<uint8_t>(op_base_ | (mode & reg::kOpModeMask)));
}

// A bounded sleep: a wait on the RESET line (which this driver drives to
// `reset_level`) for the other level. It times out after `us`; a wait that
// returns early (a board without the pin readback) is repeated for the rest,
// at most kMaxDelayRetries times.
Status Sx1276::delay_us(uint32_t us, bool reset_level) {
  const uint64_t until = clock_.now_us() + us;
  for (int i = 0; i < kMaxDelayRetries; ++i) {
    const uint64_t now = clock_.now_us();
    if (now >= until) return Status::ok;
    const Status s = reset_.wait_level(!reset_level, static_cast<uint32_t>(until - now));
    if (s != Status::ok && s != Status::timeout) return s;
  }
  return clock_.now_us() >= until ? Status::ok : Status::timeout;
}

// --- init / configuration -----------------------------------------------------

Status Sx1276::init(const Sx1276Config& cfg) {
  state_ = Sx1276State::off;
  if (!config_valid(cfg)) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  // Reset: NRESET low >= 100 us, release (driven high, as public drivers and
  // the PyCubed wiring do), then >= 5 ms before the chip is used.
  Status s = reset_.configure(hal::PinMode::output, hal::Edge::none);
  if (s != Status::ok) return s;
  reset_.write(false);
  if ((s = delay_us(kResetLowUs, false)) != Status::ok) return s;
  reset_.write(true);
  if ((s = delay_us(kResetBootUs, true)) != Status::ok) return s;
  if ((s = dio0_.configure(hal::PinMode::input, hal::Edge::rising)) != Status::ok) return s;

  uint8_t version = 0;
  if ((s = read_reg(reg::kVersion, version)) != Status::ok) return s;
  if (version != reg::kVersionSx1276) {
    ++counters_.version_mismatches;
    return Status::no_device;
  }

  // FSK sleep, then LoRa sleep (LongRangeMode changes only in sleep).
  op_base_ = static_cast<uint8_t>(reg::kOpLongRange |
                                  (cfg.frequency_hz > reg::kMidBandThresholdHz ? 0 : reg::kOpLowFrequency));
  if ((s = write_reg(reg::kOpMode, static_cast<uint8_t>(op_base_ & reg::kOpLowFrequency))) != Status::ok)
    return s;
  if ((s = set_mode(reg::kModeSleep)) != Status::ok) return s;
  uint8_t op = 0;
  if ((s = read_reg(reg::kOpMode, op)) != Status::ok) return s;
  if (op != static_cast<uint8_t>(op_base_ | reg::kModeSleep)) {
    ++counters_.mode_errors;
    return Status::io_error;
  }
  state_ = Sx1276State::standby;  // the chip answers; configure() leaves it in standby
  s = configure(cfg);
  if (s != Status::ok) state_ = Sx1276State::off;
  return s;
}

Status Sx1276::configure(const Sx1276Config& cfg) {
  if (state_ == Sx1276State::off) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if (!config_valid(cfg)) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  Status s = Status::ok;
  // Registers are written in sleep or standby; a TX or RX in progress is abandoned.
  if (state_ != Sx1276State::standby && (s = set_mode(reg::kModeStandby)) != Status::ok) return s;
  state_ = Sx1276State::standby;

  const bool lf = cfg.frequency_hz <= reg::kMidBandThresholdHz;
  const uint8_t new_base = static_cast<uint8_t>(reg::kOpLongRange | (lf ? reg::kOpLowFrequency : 0));
  if (new_base != op_base_) {  // the band bit, like LongRangeMode, is changed in sleep
    if ((s = set_mode(reg::kModeSleep)) != Status::ok) return s;
    op_base_ = new_base;
    if ((s = set_mode(reg::kModeSleep)) != Status::ok) return s;
  }

  const uint32_t frf = frf_from_hz(cfg.frequency_hz);
  const uint8_t frf_bytes[3] = {static_cast<uint8_t>(frf >> 16), static_cast<uint8_t>(frf >> 8),
                                static_cast<uint8_t>(frf)};
  const PaSetting pa = pa_setting(cfg.pa_output, cfg.power_dbm);
  const bool ldro = ldro_for(cfg);
  const uint8_t mc1 = modem_config1(cfg);
  const uint8_t mc2 = modem_config2(cfg, kDefaultSymbolTimeout);
  const uint8_t mc3 = static_cast<uint8_t>((ldro ? reg::kMc3LowDataRateOptimize : 0) | reg::kMc3AgcAutoOn);
  // Errata 2.1: sensitivity at BW 500 kHz.
  const bool bw500 = cfg.bandwidth == comms::LoraBandwidth::bw500;
  const uint8_t hbw1 = bw500 ? 0x02 : 0x03;
  // RegHighBwOptimize2 is given for two bands only: 862..1020 MHz and 410..525 MHz.
  const bool band1 = cfg.frequency_hz >= 862000000u;
  const bool band2 = cfg.frequency_hz >= 410000000u && cfg.frequency_hz <= 525000000u;
  const uint8_t hbw2 = band1 ? 0x64 : 0x7F;

  struct W {
    uint8_t addr, value;
  };
  const W writes[] = {
      {reg::kPaConfig, pa.pa_config},
      {reg::kPaDac, pa.pa_dac},
      {reg::kOcp, pa.ocp},
      {reg::kLna, reg::kLnaMaxGainBoostHf},
      {reg::kModemConfig1, mc1},
      {reg::kModemConfig2, mc2},
      {reg::kSymbTimeoutLsb, static_cast<uint8_t>(kDefaultSymbolTimeout & 0xFF)},
      {reg::kModemConfig3, mc3},
      {reg::kPreambleMsb, static_cast<uint8_t>(cfg.preamble_symbols >> 8)},
      {reg::kPreambleLsb, static_cast<uint8_t>(cfg.preamble_symbols)},
      {reg::kSyncWord, cfg.sync_word},
      {reg::kDetectOptimize, reg::kDetectOptimizeSf7to12},
      {reg::kDetectionThreshold, reg::kDetectionThresholdSf7to12},
      {reg::kHighBwOptimize1, hbw1},
      {reg::kFifoTxBaseAddr, 0x00},
      {reg::kFifoRxBaseAddr, 0x00},
      {reg::kMaxPayloadLength, 0xFF},
      {reg::kIrqFlagsMask, 0x00},
      {reg::kIrqFlags, reg::kIrqAll},
  };
  if ((s = write_burst(reg::kFrfMsb, frf_bytes, 3)) != Status::ok) return s;
  for (const W& w : writes)
    if ((s = write_reg(w.addr, w.value)) != Status::ok) return s;
  if (bw500 && (band1 || band2) && (s = write_reg(reg::kHighBwOptimize2, hbw2)) != Status::ok) return s;

  // Read back the modem configuration: a dead or mis-wired bus shows here.
  uint8_t back[2] = {0, 0};
  if ((s = read_burst(reg::kModemConfig1, back, 2)) != Status::ok) return s;
  if (back[0] != mc1 || back[1] != mc2) {
    ++counters_.mode_errors;
    return Status::io_error;
  }
  cfg_ = cfg;
  ldro_ = ldro;
  return set_mode(reg::kModeStandby);
}

Status Sx1276::standby() {
  if (state_ == Sx1276State::off) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  state_ = Sx1276State::standby;
  return set_mode(reg::kModeStandby);
}

Status Sx1276::sleep() {
  if (state_ == Sx1276State::off) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  state_ = Sx1276State::standby;  // wakes to standby on the next call
  return set_mode(reg::kModeSleep);
}

// --- TX --------------------------------------------------------------------

Result<uint32_t> Sx1276::start_tx(const uint8_t* data, size_t len) {
  if (state_ == Sx1276State::off) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if (state_ == Sx1276State::tx) {
    ++counters_.tx_busy;
    return Status::busy;
  }
  if (data == nullptr || len == 0 || len > 255) {
    ++counters_.bad_length;
    return Status::invalid_argument;
  }
  Status s = set_mode(reg::kModeStandby);  // also ends a reception
  state_ = Sx1276State::standby;
  if (s == Status::ok) s = write_reg(reg::kFifoAddrPtr, 0x00);  // = RegFifoTxBaseAddr
  if (s == Status::ok) s = write_burst(reg::kFifo, data, len);
  if (s == Status::ok) s = write_reg(reg::kPayloadLength, static_cast<uint8_t>(len));
  if (s == Status::ok) s = write_reg(reg::kDioMapping1, reg::kDio0TxDone << reg::kDio0Shift);
  if (s == Status::ok) s = write_reg(reg::kIrqFlags, reg::kIrqAll);
  if (s == Status::ok) s = set_mode(reg::kModeTx);
  if (s != Status::ok) {
    (void)set_mode(reg::kModeStandby);
    return s;
  }
  const uint32_t toa = comms::lora_time_on_air_us(airtime_params(), len);
  const uint32_t margin = toa / 8 > cfg_.tx_margin_us ? toa / 8 : cfg_.tx_margin_us;
  tx_timeout_us_ = toa + margin;
  tx_start_us_ = clock_.now_us();
  state_ = Sx1276State::tx;
  ++counters_.tx_started;
  return toa;
}

Status Sx1276::finish_tx() {
  if (state_ != Sx1276State::tx) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  uint8_t flags = 0;
  Status s = read_reg(reg::kIrqFlags, flags);
  if (s == Status::ok && (flags & reg::kIrqTxDone)) {
    state_ = Sx1276State::standby;
    s = write_reg(reg::kIrqFlags, reg::kIrqAll);
    if (s == Status::ok) s = set_mode(reg::kModeStandby);  // the chip is there already
    if (s == Status::ok) ++counters_.tx_done;
    return s;
  }
  if (s == Status::ok && clock_.now_us() < tx_deadline_us()) {
    ++counters_.tx_early_wakes;
    return Status::busy;
  }
  // No TxDone by the deadline (or the chip does not answer, counted as an SPI
  // error): back to standby.
  if (s == Status::ok) ++counters_.tx_timeouts;
  state_ = Sx1276State::standby;
  (void)set_mode(reg::kModeStandby);
  (void)write_reg(reg::kIrqFlags, reg::kIrqAll);
  return s == Status::ok ? Status::timeout : s;
}

Status Sx1276::poll_tx_done() {
  if (state_ != Sx1276State::tx) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  for (int i = 0; i < kMaxTxPolls; ++i) {
    const uint64_t now = clock_.now_us();
    const uint64_t deadline = tx_deadline_us();
    if (now < deadline) (void)dio0_.wait_level(true, static_cast<uint32_t>(deadline - now));
    const Status s = finish_tx();
    if (s != Status::busy) return s;
  }
  // Woken early every time: declare the timeout rather than wait again.
  ++counters_.tx_timeouts;
  state_ = Sx1276State::standby;
  (void)set_mode(reg::kModeStandby);
  (void)write_reg(reg::kIrqFlags, reg::kIrqAll);
  return Status::timeout;
}

// --- RX --------------------------------------------------------------------

Status Sx1276::start_rx_continuous() { return start_rx(reg::kModeRxContinuous, kDefaultSymbolTimeout); }

Status Sx1276::start_rx_single(uint16_t symbol_timeout) {
  if (symbol_timeout < 4 || symbol_timeout > 1023) {
    ++counters_.config_rejected;
    return Status::invalid_argument;
  }
  return start_rx(reg::kModeRxSingle, symbol_timeout);
}

Status Sx1276::start_rx(uint8_t mode, uint16_t symbol_timeout) {
  if (state_ == Sx1276State::off) {
    ++counters_.not_ready;
    return Status::no_device;
  }
  if (state_ == Sx1276State::tx) {
    ++counters_.tx_busy;
    return Status::busy;
  }
  Status s = set_mode(reg::kModeStandby);
  state_ = Sx1276State::standby;
  if (s == Status::ok) s = write_reg(reg::kFifoAddrPtr, 0x00);  // = RegFifoRxBaseAddr
  if (s == Status::ok) s = write_reg(reg::kDioMapping1, reg::kDio0RxDone << reg::kDio0Shift);
  if (s == Status::ok) s = write_reg(reg::kIrqFlags, reg::kIrqAll);
  if (s == Status::ok) s = write_reg(reg::kModemConfig2, modem_config2(cfg_, symbol_timeout));
  if (s == Status::ok) s = write_reg(reg::kSymbTimeoutLsb, static_cast<uint8_t>(symbol_timeout));
  if (s == Status::ok) s = set_mode(mode);
  if (s != Status::ok) {
    (void)set_mode(reg::kModeStandby);
    return s;
  }
  const bool single = mode == reg::kModeRxSingle;
  rx_window_us_ =
      single ? symbol_timeout * comms::lora_symbol_time_us(cfg_.spreading_factor, cfg_.bandwidth) +
                   comms::lora_time_on_air_us(airtime_params(), 255)
             : 0;
  state_ = single ? Sx1276State::rx_single : Sx1276State::rx_continuous;
  ++counters_.rx_started;
  return Status::ok;
}

Result<Sx1276Packet> Sx1276::read_packet(uint8_t* buf, size_t cap) {
  if (state_ != Sx1276State::rx_continuous && state_ != Sx1276State::rx_single) {
    ++counters_.not_ready;
    return Status::invalid_argument;
  }
  const bool single = state_ == Sx1276State::rx_single;
  // RegFifoRxCurrentAddr, RegIrqFlagsMask, RegIrqFlags, RegRxNbBytes in one burst.
  uint8_t st[4] = {0, 0, 0, 0};
  Status s = read_burst(reg::kFifoRxCurrentAddr, st, 4);
  if (s != Status::ok) return s;
  const uint8_t current = st[0], flags = st[2], length = st[3];
  auto done = [&](Status result) -> Status {
    const Status c = write_reg(reg::kIrqFlags, reg::kIrqAll);
    if (single) state_ = Sx1276State::standby;  // the chip is in standby after RxDone/RxTimeout
    return c == Status::ok ? result : c;
  };
  if (flags & reg::kIrqRxTimeout) {
    ++counters_.rx_timeouts;
    return done(Status::timeout);
  }
  if (!(flags & reg::kIrqRxDone)) {
    ++counters_.rx_not_ready;
    return Status::busy;
  }
  if (flags & reg::kIrqPayloadCrcError) {
    ++counters_.crc_errors;
    return done(Status::crc_error);
  }
  if (buf == nullptr || length > cap) {
    ++counters_.rx_overflows;
    return done(Status::overflow);
  }
  Sx1276Packet p;
  uint8_t q[2] = {0, 0};
  uint8_t fei[3] = {0, 0, 0};
  s = write_reg(reg::kFifoAddrPtr, current);
  if (s == Status::ok && length) s = read_burst(reg::kFifo, buf, length);
  if (s == Status::ok) s = read_burst(reg::kPktSnrValue, q, 2);
  if (s == Status::ok) s = read_burst(reg::kFeiMsb, fei, 3);
  if (s != Status::ok) return s;
  p.length = length;
  p.raw_snr = q[0];
  p.raw_rssi = q[1];
  p.snr_db = static_cast<float>(static_cast<int8_t>(q[0])) * 0.25f;
  p.rssi_dbm = packet_rssi_dbm(q[1], static_cast<int8_t>(q[0]), cfg_.frequency_hz);
  p.freq_error_hz = freq_error_hz((uint32_t{fei[0]} << 16) | (uint32_t{fei[1]} << 8) | fei[2], cfg_.bandwidth);
  s = done(Status::ok);
  if (s != Status::ok) return s;
  ++counters_.rx_packets;
  return p;
}

}  // namespace swarmsat::drivers
