#include "port_host/sim/devices/sx1276_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace swarmsat::sim {

namespace {

// Register addresses (LoRa page; SX1276 datasheet §6.4).
constexpr uint8_t kFifo = 0x00, kOpMode = 0x01, kFrfMsb = 0x06, kFrfMid = 0x07, kFrfLsb = 0x08;
constexpr uint8_t kPaConfig = 0x09, kFifoAddrPtr = 0x0D, kFifoTxBase = 0x0E, kFifoRxBase = 0x0F;
constexpr uint8_t kFifoRxCurrent = 0x10, kIrqMask = 0x11, kIrqFlags = 0x12, kRxNbBytes = 0x13;
constexpr uint8_t kPktSnr = 0x19, kPktRssi = 0x1A, kRssi = 0x1B, kModemConfig1 = 0x1D;
constexpr uint8_t kModemConfig2 = 0x1E, kSymbTimeoutLsb = 0x1F, kPreambleMsb = 0x20, kPreambleLsb = 0x21;
constexpr uint8_t kPayloadLength = 0x22, kModemConfig3 = 0x26, kFeiMsb = 0x28, kFeiMid = 0x29, kFeiLsb = 0x2A;
constexpr uint8_t kSyncWord = 0x39, kDioMapping1 = 0x40, kVersion = 0x42, kPaDac = 0x4D;

constexpr uint8_t kIrqRxTimeout = 0x80, kIrqRxDone = 0x40, kIrqCrcError = 0x20, kIrqValidHeader = 0x10;
constexpr uint8_t kIrqTxDone = 0x08, kIrqCadDone = 0x04;

constexpr uint8_t kLongRange = 0x80;
constexpr uint8_t kModeSleep = 0, kModeStandby = 1, kModeTx = 3, kModeRxCont = 5, kModeRxSingle = 6;

constexpr uint64_t kBootUs = 5000;  // datasheet §7.2.2: ready 5 ms after NRESET release
constexpr uint32_t kMidBandHz = 525000000;  // above: HF port (RSSI offset -157), else LF (-164)

bool read_only(uint8_t a) {
  return a == kFifoRxCurrent || a == kRxNbBytes || (a >= 0x14 && a <= 0x1C) ||
         (a >= kFeiMsb && a <= kFeiLsb) || a == kVersion;
}

}  // namespace

void Sx1276Model::power_on_reset() {
  std::memset(regs_, 0, sizeof regs_);
  std::memset(fifo_, 0, sizeof fifo_);
  // Reset values (datasheet table 41/42, LoRa column where it differs).
  regs_[kOpMode] = 0x09;  // FSK, LowFrequencyModeOn, standby
  regs_[kFrfMsb] = 0x6C;
  regs_[kFrfMid] = 0x80;
  regs_[kFrfLsb] = 0x00;
  regs_[kPaConfig] = 0x4F;
  regs_[0x0A] = 0x09;  // RegPaRamp
  regs_[0x0B] = 0x2B;  // RegOcp
  regs_[0x0C] = 0x20;  // RegLna
  regs_[kFifoTxBase] = 0x80;
  regs_[kFifoRxBase] = 0x00;
  regs_[kModemConfig1] = 0x72;
  regs_[kModemConfig2] = 0x70;
  regs_[kSymbTimeoutLsb] = 0x64;
  regs_[kPreambleLsb] = 0x08;
  regs_[kPayloadLength] = 0x01;
  regs_[0x23] = 0xFF;  // RegMaxPayloadLength
  regs_[kModemConfig3] = 0x04;
  regs_[0x31] = 0xC3;  // RegDetectOptimize
  regs_[0x36] = 0x03;
  regs_[0x37] = 0x0A;  // RegDetectionThreshold
  regs_[kSyncWord] = 0x12;
  regs_[kVersion] = version_;
  regs_[kPaDac] = 0x84;
  rx_write_ptr_ = 0;
  tx_end_us_ = kNoEvent;
  rx_timeout_us_ = kNoEvent;
}

uint32_t Sx1276Model::frequency_hz() const {
  const uint64_t frf = (uint64_t{regs_[kFrfMsb]} << 16) | (uint64_t{regs_[kFrfMid]} << 8) | regs_[kFrfLsb];
  return static_cast<uint32_t>((frf * 32000000u + (1u << 18)) >> 19);
}

rf::LoraAirParams Sx1276Model::air_params() const {
  rf::LoraAirParams p;
  p.spreading_factor = regs_[kModemConfig2] >> 4;
  p.bandwidth_hz = rf::sx127x_bandwidth_hz(regs_[kModemConfig1] >> 4);
  p.coding_rate = (regs_[kModemConfig1] >> 1) & 0x07;
  p.preamble_symbols = (regs_[kPreambleMsb] << 8) | regs_[kPreambleLsb];
  p.implicit_header = (regs_[kModemConfig1] & 0x01) != 0;
  p.crc_on = (regs_[kModemConfig2] & 0x04) != 0;
  p.low_data_rate = (regs_[kModemConfig3] & 0x08) != 0;
  return p;
}

double Sx1276Model::tx_power_dbm() const {
  const uint8_t pa = regs_[kPaConfig];
  const int op = pa & 0x0F;
  if (pa & 0x80) return (regs_[kPaDac] & 0x07) == 0x07 ? 5.0 + op : 2.0 + op;  // PA_BOOST
  const double pmax = 10.8 + 0.6 * ((pa >> 4) & 0x07);                        // RFO
  return pmax - (15 - op);
}

uint64_t Sx1276Model::next_event_us() const { return std::min(tx_end_us_, rx_timeout_us_); }

void Sx1276Model::advance_to(uint64_t now_us) {
  for (;;) {
    const uint64_t t = next_event_us();
    if (t == kNoEvent || t > now_us) break;
    regs_[kOpMode] = static_cast<uint8_t>((regs_[kOpMode] & ~0x07) | kModeStandby);
    if (t == tx_end_us_) {
      tx_end_us_ = kNoEvent;
      raise(t, kIrqTxDone);
    } else {
      rx_timeout_us_ = kNoEvent;
      raise(t, kIrqRxTimeout);
    }
    notify_rx(t);
  }
}

Sx1276Model::RxState Sx1276Model::rx_state() const {
  RxState s;
  const uint8_t mode = regs_[kOpMode] & 0x07;
  s.listening = !in_reset_ && lora() && (mode == kModeRxCont || mode == kModeRxSingle);
  if (s.listening) {
    const rf::LoraAirParams p = air_params();
    s.frequency_hz = frequency_hz();
    s.spreading_factor = p.spreading_factor;
    s.bandwidth_hz = p.bandwidth_hz;
  }
  return s;
}

void Sx1276Model::notify_rx(uint64_t at_us) {
  const uint8_t key = static_cast<uint8_t>((regs_[kOpMode] & 0x87) | (in_reset_ ? 0x40 : 0));
  if (key != last_mode_key_) {
    last_mode_key_ = key;
    if (mode_listener_) mode_listener_(at_us);
  }
  const RxState now = rx_state();
  if (now == last_rx_) return;
  last_rx_ = now;
  if (rx_listener_) rx_listener_(at_us, now);
}

void Sx1276Model::raise(uint64_t at_us, uint8_t irq) {
  regs_[kIrqFlags] |= static_cast<uint8_t>(irq & ~regs_[kIrqMask]);
  update_dio0(at_us);
}

void Sx1276Model::update_dio0(uint64_t at_us) {
  static constexpr uint8_t kSource[4] = {kIrqRxDone, kIrqTxDone, kIrqCadDone, 0};
  const uint8_t src = kSource[(regs_[kDioMapping1] >> 6) & 0x03];
  const bool level = !in_reset_ && lora() && (regs_[kIrqFlags] & src) != 0;
  if (level == dio0_) return;
  dio0_ = level;
  if (dio0_listener_) dio0_listener_(at_us, level);
}

void Sx1276Model::set_reset_line(uint64_t now_us, bool level) {
  advance_to(now_us);
  if (!level) {
    if (!in_reset_) ++resets_;
    in_reset_ = true;
    power_on_reset();
    update_dio0(now_us);
    notify_rx(now_us);
  } else if (in_reset_) {
    in_reset_ = false;
    boot_ready_us_ = now_us + kBootUs;
  }
}

void Sx1276Model::transfer(uint64_t now_us, const uint8_t* tx, uint8_t* rx, size_t len) {
  ++spi_transactions_;
  advance_to(now_us);
  if (rx) std::memset(rx, 0, len);
  if (len == 0 || tx == nullptr) return;
  if (in_reset_ || now_us < boot_ready_us_) {
    ++ignored_accesses_;
    return;
  }
  uint8_t addr = tx[0] & 0x7F;
  const bool write = (tx[0] & 0x80) != 0;
  for (size_t i = 1; i < len; ++i) {
    if (addr == kFifo) {  // the FIFO window: RegFifoAddrPtr advances, the address does not
      const uint8_t ptr = regs_[kFifoAddrPtr];
      if (write)
        fifo_[ptr] = tx[i];
      else if (rx)
        rx[i] = fifo_[ptr];
      regs_[kFifoAddrPtr] = static_cast<uint8_t>(ptr + 1);
      continue;
    }
    if (write)
      write_reg(now_us, addr, tx[i]);
    else if (rx)
      rx[i] = read_reg(addr);
    addr = static_cast<uint8_t>((addr + 1) & 0x7F);
  }
}

uint8_t Sx1276Model::read_reg(uint8_t addr) { return regs_[addr & 0x7F]; }

void Sx1276Model::write_reg(uint64_t now_us, uint8_t addr, uint8_t value) {
  if (addr == kOpMode) {
    set_mode(now_us, value);
  } else if (addr == kIrqFlags) {
    regs_[kIrqFlags] &= static_cast<uint8_t>(~value);  // write 1 to clear
    update_dio0(now_us);
  } else if (!read_only(addr)) {
    regs_[addr] = value;
    if (addr == kDioMapping1) update_dio0(now_us);
    notify_rx(now_us);  // a carrier or modem change while listening
  }
}

void Sx1276Model::set_mode(uint64_t now_us, uint8_t value) {
  const uint8_t old = regs_[kOpMode];
  const uint8_t old_mode = old & 0x07;
  // LongRangeMode can be changed only in sleep; elsewhere the bit is kept.
  if (old_mode != kModeSleep) value = static_cast<uint8_t>((value & ~kLongRange) | (old & kLongRange));
  regs_[kOpMode] = value;
  const uint8_t mode = value & 0x07;
  if (mode != kModeTx) tx_end_us_ = kNoEvent;
  if (mode != kModeRxSingle) rx_timeout_us_ = kNoEvent;
  if (!lora()) {  // FSK/OOK is not modelled beyond register storage
    tx_end_us_ = rx_timeout_us_ = kNoEvent;
    update_dio0(now_us);
    notify_rx(now_us);
    return;
  }
  if (mode == kModeSleep) std::memset(fifo_, 0, sizeof fifo_);  // the FIFO is cleared in sleep
  if (mode == kModeTx && old_mode != kModeTx) {
    TxFrame f;
    f.start_us = now_us;
    f.frequency_hz = frequency_hz();
    f.air = air_params();
    f.sync_word = regs_[kSyncWord];
    f.power_dbm = tx_power_dbm();
    const uint8_t n = regs_[kPayloadLength];
    const uint8_t base = regs_[kFifoTxBase];
    f.payload.resize(n);
    for (uint8_t i = 0; i < n; ++i) f.payload[i] = fifo_[static_cast<uint8_t>(base + i)];
    f.end_us = now_us + rf::lora_time_on_air_us(f.air, n);
    if (!tx_stuck_) tx_end_us_ = f.end_us;
    tx_log_.push_back(f);
    if (tx_listener_) tx_listener_(tx_log_.back());
  }
  if ((mode == kModeRxCont || mode == kModeRxSingle) && old_mode != mode) {
    rx_write_ptr_ = regs_[kFifoRxBase];
    if (mode == kModeRxSingle) {
      const uint32_t symbols = ((regs_[kModemConfig2] & 0x03u) << 8) | regs_[kSymbTimeoutLsb];
      rx_timeout_us_ = now_us + static_cast<uint64_t>(std::llround(
                                    symbols * rf::lora_symbol_time_s(air_params()) * 1e6));
    }
  }
  update_dio0(now_us);
  notify_rx(now_us);
}

bool Sx1276Model::deliver(uint64_t now_us, const uint8_t* bytes, size_t len, double rssi_dbm,
                          double snr_db, bool crc_ok, double freq_error_hz) {
  advance_to(now_us);
  const uint8_t mode = regs_[kOpMode] & 0x07;
  if (in_reset_ || !lora() || (mode != kModeRxCont && mode != kModeRxSingle) || len == 0 ||
      len > 255 || bytes == nullptr) {
    ++missed_;
    return false;
  }
  const uint8_t start = rx_write_ptr_;
  for (size_t i = 0; i < len; ++i) fifo_[static_cast<uint8_t>(start + i)] = bytes[i];
  rx_write_ptr_ = static_cast<uint8_t>(start + len);
  regs_[kFifoRxCurrent] = start;
  regs_[kRxNbBytes] = static_cast<uint8_t>(len);

  // SNR: RegPktSnrValue = SNR * 4 (int8). RSSI: packet strength = offset +
  // PktRssi (+ SNR when SNR < 0), inverted with the quantised SNR.
  const long snr_q = std::clamp(std::lround(snr_db * 4.0), -128L, 127L);
  regs_[kPktSnr] = static_cast<uint8_t>(static_cast<int8_t>(snr_q));
  const double offset = frequency_hz() > kMidBandHz ? -157.0 : -164.0;
  const double snr_term = snr_q < 0 ? snr_q / 4.0 : 0.0;
  const long pkt_rssi = std::clamp(std::lround(rssi_dbm - offset - snr_term), 0L, 255L);
  regs_[kPktRssi] = static_cast<uint8_t>(pkt_rssi);
  regs_[kRssi] = static_cast<uint8_t>(pkt_rssi);
  // FEI: FreqError = f_err * Fxtal / 2^24 * 500 kHz / BW, 20-bit two's complement.
  const double bw = rf::sx127x_bandwidth_hz(regs_[kModemConfig1] >> 4);
  long fei = bw > 0 ? std::lround(freq_error_hz * 32e6 / 16777216.0 * 500e3 / bw) : 0;
  fei = std::clamp(fei, -524288L, 524287L);
  const uint32_t raw = static_cast<uint32_t>(fei) & 0xFFFFFu;
  regs_[kFeiMsb] = static_cast<uint8_t>(raw >> 16);
  regs_[kFeiMid] = static_cast<uint8_t>(raw >> 8);
  regs_[kFeiLsb] = static_cast<uint8_t>(raw);

  if (mode == kModeRxSingle) {
    regs_[kOpMode] = static_cast<uint8_t>((regs_[kOpMode] & ~0x07) | kModeStandby);
    rx_timeout_us_ = kNoEvent;
  }
  raise(now_us, static_cast<uint8_t>(kIrqValidHeader | kIrqRxDone | (crc_ok ? 0 : kIrqCrcError)));
  notify_rx(now_us);
  return true;
}

}  // namespace swarmsat::sim
