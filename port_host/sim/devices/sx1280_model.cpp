#include "port_host/sim/devices/sx1280_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace swarmsat::sim {

namespace {

// Opcodes (hardware-facts.md §1.2).
constexpr uint8_t kGetStatus = 0xC0, kWriteRegister = 0x18, kReadRegister = 0x19;
constexpr uint8_t kWriteBuffer = 0x1A, kReadBuffer = 0x1B, kSetSleep = 0x84, kSetStandby = 0x80;
constexpr uint8_t kSetFs = 0xC1, kSetTx = 0x83, kSetRx = 0x82, kSetRxDutyCycle = 0x94;
constexpr uint8_t kSetCad = 0xC5, kSetCadParams = 0x88, kSetTxCw = 0xD1, kSetTxPreamble = 0xD2;
constexpr uint8_t kSetPacketType = 0x8A, kGetPacketType = 0x03, kSetRfFrequency = 0x86;
constexpr uint8_t kSetTxParams = 0x8E, kSetBufferBase = 0x8F, kSetModulationParams = 0x8B;
constexpr uint8_t kSetPacketParams = 0x8C, kGetRxBufferStatus = 0x17, kGetPacketStatus = 0x1D;
constexpr uint8_t kGetRssiInst = 0x1F, kSetDioIrqParams = 0x8D, kGetIrqStatus = 0x15;
constexpr uint8_t kClrIrqStatus = 0x97, kSetRegulatorMode = 0x96, kSetSaveContext = 0xD5;
constexpr uint8_t kSetAutoTx = 0x98, kSetAutoFs = 0x9E, kSetLongPreamble = 0x9B;
constexpr uint8_t kSetRangingRole = 0xA3, kSetAdvancedRanging = 0x9A, kCalibrate = 0x89;

// IRQ bits (§1.3).
constexpr uint16_t kIrqTxDone = 0x0001, kIrqRxDone = 0x0002, kIrqHeaderValid = 0x0010;
constexpr uint16_t kIrqCrcError = 0x0040, kIrqSlaveResponseDone = 0x0080, kIrqSlaveDiscard = 0x0100;
constexpr uint16_t kIrqMasterResultValid = 0x0200, kIrqMasterTimeout = 0x0400;
constexpr uint16_t kIrqSlaveRequestValid = 0x0800, kIrqCadDone = 0x1000, kIrqRxTxTimeout = 0x4000;
constexpr uint16_t kIrqPreambleDetected = 0x8000;

// Command status field (status bits 4:2).
constexpr uint8_t kCmdOk = 1, kCmdDataAvailable = 2, kCmdTimeout = 3, kCmdError = 4, kCmdFailure = 5,
                  kCmdTxDone = 6;

// Registers (§1.4, §1.5).
constexpr uint16_t kRegVersion = 0x01F0, kRegFei = 0x0954, kRegMasterAddr = 0x0912;
constexpr uint16_t kRegSlaveAddr = 0x0916, kRegResultMux = 0x0924, kRegSfTweak = 0x0925;
constexpr uint16_t kRegSyncWord = 0x0944, kRegResult = 0x0961, kRegRangingRssi = 0x0964;
constexpr uint16_t kRegFreeze = 0x097F;

constexpr char kVersionString[17] = "SX1280 SIM MODEL";  // RL checks the first six bytes
constexpr size_t kRangingPayload = 4;  // a ranging frame carries the 32-bit address (assumed)
constexpr double kSpeedOfLight = 299792458.0;
constexpr double kPi = 3.14159265358979323846;

bool read_only(uint16_t a) {
  return (a >= kRegVersion && a < kRegVersion + 16) || (a >= kRegFei && a <= kRegFei + 2) ||
         (a >= kRegResult && a <= kRegRangingRssi);
}

uint8_t clamp_u8(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

bool valid_sf_code(uint8_t c, bool ranging) {
  const uint8_t hi = c >> 4;
  return (c & 0x0F) == 0 && hi >= 5 && hi <= (ranging ? 10 : 12);
}

}  // namespace

double Sx1280Model::bandwidth_hz(uint8_t code) {
  switch (code) {
    case 0x0A:
      return 1625000.0;
    case 0x18:
      return 812500.0;
    case 0x26:
      return 406250.0;
    case 0x34:
      return 203125.0;
    default:
      return 0.0;
  }
}

double Sx1280Model::time_on_air_s(const rf::LoraAirParams &p, size_t payload_len) {
  return rf::sx1280_time_on_air_s(p, payload_len);
}

uint64_t Sx1280Model::time_on_air_us(const rf::LoraAirParams &p, size_t payload_len) {
  return rf::sx1280_time_on_air_us(p, payload_len);
}

double Sx1280Model::ranging_sigma_m(const RangingNoise &n, int sf, double bw_hz, double snr_master_db,
                                    double snr_slave_db) {
  if (n.fixed_sigma_m >= 0) return n.fixed_sigma_m;
  if (bw_hz <= 0) return 0;
  const double floor = n.floor_m_at_1625 * 1625e3 / bw_hz;
  auto leg = [&](double snr_db) {
    const double es_n0 = std::pow(10.0, snr_db / 10.0) * std::ldexp(1.0, sf);
    return std::sqrt(3.0) / (kPi * bw_hz * std::sqrt(2.0 * es_n0));
  };
  const double tm = leg(snr_master_db), ts = leg(snr_slave_db);
  const double thermal = n.impl_factor * 0.5 * kSpeedOfLight * std::sqrt(tm * tm + ts * ts);
  return std::sqrt(floor * floor + thermal * thermal);
}

Sx1280Model::Sx1280Model() : Sx1280Model(Params{}) {}

Sx1280Model::Sx1280Model(const Params &p) : p_(p), rng_(p.seed) { power_on_reset(); }

void Sx1280Model::reset_config() {
  std::memset(regs_, 0, sizeof regs_);
  std::memcpy(regs_ + kRegVersion, kVersionString, 16);
  regs_[kRegSyncWord] = 0x14;  // a LoRa private sync word (0x1424)
  regs_[kRegSyncWord + 1] = 0x24;
  regs_[0x091E] = 127;  // ranging filter window (SEM default)
  packet_type_ = PacketType::gfsk;
  std::memset(mod_, 0, sizeof mod_);
  std::memset(pkt_, 0, sizeof pkt_);
  rf_[0] = 0xB8;  // 2400 MHz
  rf_[1] = 0x9D;
  rf_[2] = 0x8A;
  tx_power_ = 0x1F;
  tx_ramp_ = 0xE0;
  tx_base_ = rx_base_ = 0;
  regulator_ = 0;
  ranging_role_ = 0;
  advanced_ranging_ = 0;
  cad_symbols_ = 0;
  irq_mask_ = 0;
  std::memset(dio_mask_, 0, sizeof dio_mask_);
}

void Sx1280Model::power_on_reset() {
  reset_config();
  std::memset(buf_, 0, sizeof buf_);
  std::memset(pkt_status_, 0, sizeof pkt_status_);
  irq_ = 0;
  rx_len_ = 0;
  cmd_status_ = 0;
  mode_ = Mode::stdby_rc;
  cancel_activity();
}

void Sx1280Model::cancel_activity() {
  tx_end_us_ = rx_timeout_at_ = cad_end_us_ = master_deadline_us_ = slave_resp_end_us_ = kNoEvent;
  master_pending_ = false;
  rx_continuous_ = false;
}

// --- register views
// ------------------------------------------------------------

uint32_t Sx1280Model::frequency_hz() const {
  const uint64_t rf = (uint64_t{rf_[0]} << 16) | (uint64_t{rf_[1]} << 8) | rf_[2];
  return static_cast<uint32_t>((rf * 52000000u + (1u << 17)) >> 18);
}

rf::LoraAirParams Sx1280Model::air_params() const {
  rf::LoraAirParams a;
  a.spreading_factor = mod_[0] >> 4;
  a.bandwidth_hz = bandwidth_hz(mod_[1]);
  static constexpr int kCr[8] = {1, 1, 2, 3, 4, 1, 2, 4};  // long interleave: ToA approximated
  a.coding_rate = kCr[mod_[2] & 0x07];
  const int mant = pkt_[0] & 0x0F, exp = pkt_[0] >> 4;
  a.preamble_symbols = mant << exp;
  a.implicit_header = pkt_[1] == 0x80;
  a.crc_on = (pkt_[3] & 0x20) != 0;
  a.low_data_rate = a.spreading_factor >= 11;
  return a;
}

uint32_t Sx1280Model::slave_address() const {
  return (uint32_t{regs_[kRegSlaveAddr]} << 24) | (uint32_t{regs_[kRegSlaveAddr + 1]} << 16) |
         (uint32_t{regs_[kRegSlaveAddr + 2]} << 8) | regs_[kRegSlaveAddr + 3];
}

uint32_t Sx1280Model::request_address() const {
  return (uint32_t{regs_[kRegMasterAddr]} << 24) | (uint32_t{regs_[kRegMasterAddr + 1]} << 16) |
         (uint32_t{regs_[kRegMasterAddr + 2]} << 8) | regs_[kRegMasterAddr + 3];
}

uint8_t Sx1280Model::status_byte() const {
  return static_cast<uint8_t>((static_cast<uint8_t>(mode_) << 5) | ((cmd_status_ & 0x07) << 2) | 0x01);
}

Sx1280Model::RxState Sx1280Model::rx_state() const {
  RxState s;
  const bool lora = packet_type_ == PacketType::lora;
  const bool slave = packet_type_ == PacketType::ranging && !ranging_master();
  s.listening =
      !in_reset_ && mode_ == Mode::rx && cad_end_us_ == kNoEvent && (lora || slave) && !master_pending_;
  if (s.listening) {
    s.packet_type = packet_type_;
    s.ranging_slave = slave;
    s.frequency_hz = frequency_hz();
    s.spreading_factor = mod_[0] >> 4;
    s.bandwidth_hz = bandwidth_hz(mod_[1]);
  }
  return s;
}

uint32_t Sx1280Model::timeout_us(uint8_t base, uint16_t count) const {
  static constexpr double kStep[4] = {15.625, 62.5, 1000.0, 4000.0};
  return static_cast<uint32_t>(std::llround(kStep[base & 0x03] * count));
}

uint64_t Sx1280Model::leg_us() const { return time_on_air_us(air_params(), kRangingPayload); }

bool Sx1280Model::sf_register_ok() const {
  const int sf = mod_[0] >> 4;
  const uint8_t want = sf <= 6 ? 0x1E : sf <= 8 ? 0x37 : 0x32;
  return regs_[kRegSfTweak] == want;
}

double Sx1280Model::gaussian() {
  // Box-Muller on the 53-bit uniforms of mt19937_64: the same draws on every
  // platform, unlike std::normal_distribution.
  const double u1 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// --- lines and events
// ------------------------------------------------------------

void Sx1280Model::update_busy(uint64_t at_us) {
  const bool level = in_reset_ || busy_stuck_ || mode_ == Mode::sleep || at_us < busy_until_;
  if (level == busy_) return;
  busy_ = level;
  if (busy_listener_) busy_listener_(at_us, level);
}

void Sx1280Model::set_busy_for(uint64_t now_us, uint32_t us) {
  busy_until_ = std::max(busy_until_, now_us + us);
  update_busy(now_us);
}

void Sx1280Model::set_busy_stuck(bool stuck) {
  busy_stuck_ = stuck;
  update_busy(busy_until_);
}

void Sx1280Model::update_dio1(uint64_t at_us) {
  const bool level = !in_reset_ && (irq_ & dio_mask_[0]) != 0;
  if (level == dio1_) return;
  dio1_ = level;
  if (dio1_listener_) dio1_listener_(at_us, level);
}

void Sx1280Model::raise(uint64_t at_us, uint16_t irq) {
  irq_ |= static_cast<uint16_t>(irq & irq_mask_);
  update_dio1(at_us);
}

void Sx1280Model::notify(uint64_t at_us) {
  const uint8_t key = static_cast<uint8_t>(static_cast<uint8_t>(mode_) | (in_reset_ ? 0x80 : 0));
  if (key != last_mode_key_) {
    last_mode_key_ = key;
    if (mode_listener_) mode_listener_(at_us);
  }
  const RxState now = rx_state();
  if (now == last_rx_) return;
  last_rx_ = now;
  if (rx_listener_) rx_listener_(at_us, now);
}

void Sx1280Model::set_mode(uint64_t at_us, Mode m) {
  mode_ = m;
  notify(at_us);
}

uint64_t Sx1280Model::next_event_us() const {
  uint64_t t = std::min({tx_end_us_, rx_timeout_at_, cad_end_us_, master_deadline_us_, slave_resp_end_us_});
  if (busy_ && !in_reset_ && !busy_stuck_ && mode_ != Mode::sleep) t = std::min(t, busy_until_);
  return t;
}

void Sx1280Model::advance_to(uint64_t now_us) {
  for (int guard = 0; guard < 64; ++guard) {
    const uint64_t t = next_event_us();
    if (t == kNoEvent || t > now_us) break;
    if (busy_ && t == busy_until_ && !in_reset_ && !busy_stuck_ && mode_ != Mode::sleep) {
      update_busy(t);
    } else if (t == tx_end_us_) {
      tx_end_us_ = kNoEvent;
      if (master_pending_) {  // the request is out: listen for the response
        set_mode(t, Mode::rx);
      } else {
        rx_timeout_at_ = kNoEvent;
        cmd_status_ = kCmdTxDone;
        set_mode(t, Mode::stdby_rc);
        raise(t, kIrqTxDone);
      }
    } else if (t == rx_timeout_at_) {
      rx_timeout_at_ = kNoEvent;
      tx_end_us_ = kNoEvent;
      cmd_status_ = kCmdTimeout;
      set_mode(t, Mode::stdby_rc);
      raise(t, kIrqRxTxTimeout);
    } else if (t == cad_end_us_) {
      cad_end_us_ = kNoEvent;
      set_mode(t, Mode::stdby_rc);
      raise(t, kIrqCadDone);
    } else if (t == master_deadline_us_) {
      master_deadline_us_ = kNoEvent;
      tx_end_us_ = kNoEvent;
      master_pending_ = false;
      ++ranging_timeouts_;
      set_mode(t, Mode::stdby_rc);
      raise(t, kIrqMasterTimeout);
    } else if (t == slave_resp_end_us_) {
      slave_resp_end_us_ = kNoEvent;
      ++slave_responses_;
      set_mode(t, rx_continuous_ ? Mode::rx : Mode::stdby_rc);
      raise(t, kIrqSlaveResponseDone);
    } else {
      break;  // cannot happen: every event above is handled
    }
  }
}

void Sx1280Model::set_reset_line(uint64_t now_us, bool level) {
  advance_to(now_us);
  if (!level) {
    if (!in_reset_) ++resets_;
    in_reset_ = true;
    busy_stuck_ = false;
    power_on_reset();
    update_busy(now_us);
    update_dio1(now_us);
    notify(now_us);
  } else if (in_reset_) {
    in_reset_ = false;
    mode_ = Mode::stdby_rc;
    busy_until_ = now_us + p_.timing.boot_us;
    update_busy(now_us);
    notify(now_us);
  }
}

// --- SPI
// -------------------------------------------------------------------------

void Sx1280Model::transfer(uint64_t now_us, const uint8_t *tx, uint8_t *rx, size_t len) {
  ++spi_transactions_;
  advance_to(now_us);
  if (rx) std::memset(rx, 0, len);
  if (len == 0 || tx == nullptr) return;
  if (in_reset_) {
    ++ignored_accesses_;
    return;
  }
  if (mode_ == Mode::sleep) {  // the falling NSS edge wakes the chip; the command is lost
    ++wakeups_;
    const bool retention = (sleep_config_ & 0x01) != 0;
    if (!retention) reset_config();
    if ((sleep_config_ & 0x02) == 0) std::memset(buf_, 0, sizeof buf_);
    busy_until_ = now_us + (retention ? p_.timing.wake_retention_us : p_.timing.wake_cold_us);
    cmd_status_ = 0;
    set_mode(now_us, Mode::stdby_rc);
    update_busy(now_us);
    return;
  }
  if (busy_) {
    ++busy_violations_;
    return;
  }
  const uint8_t status = status_byte();
  if (rx)
    for (size_t i = 0; i < len; ++i) rx[i] = status;
  execute(now_us, tx, rx, len);
}

void Sx1280Model::execute(uint64_t now_us, const uint8_t *tx, uint8_t *rx, size_t len) {
  const uint8_t op = tx[0];
  const size_t np = len - 1;  // parameter bytes
  const uint8_t *a = tx + 1;
  const bool standby = mode_ == Mode::stdby_rc || mode_ == Mode::stdby_xosc;
  const bool lora_like = packet_type_ == PacketType::lora || packet_type_ == PacketType::ranging;
  uint32_t busy_us = p_.timing.command_us;
  uint8_t result = kCmdOk;
  auto need = [&](size_t n) {
    if (np >= n) return true;
    result = kCmdError;
    return false;
  };
  auto get = [&](const uint8_t *data,
                 size_t n) {  // Get*: NOP (status) then data
    if (rx)
      for (size_t i = 0; i < n && 2 + i < len; ++i) rx[2 + i] = data[i];
  };

  switch (op) {
    case kGetStatus:
      return;  // neither BUSY nor a change of the reported status
    case kWriteRegister:
      if (need(2)) {
        uint16_t addr = static_cast<uint16_t>((a[0] << 8) | a[1]);
        for (size_t i = 2; i < np; ++i) write_reg(now_us, addr++, a[i]);
      }
      break;
    case kReadRegister:
      if (need(3)) {
        const uint16_t addr = static_cast<uint16_t>((a[0] << 8) | a[1]);
        const size_t n = len > 4 ? len - 4 : 0;
        const bool result_read = n > 0 && addr <= kRegResult + 2 && addr + n > kRegResult;
        if (result_read && (regs_[kRegFreeze] & 0x02) == 0) ++unfrozen_reads_;
        if (result_read && ((regs_[kRegResultMux] >> 4) & 0x03) != 0) ++nonraw_reads_;
        for (size_t i = 0; i < n; ++i) {
          const uint8_t v = read_reg(static_cast<uint16_t>(addr + i));
          if (rx) rx[4 + i] = v;
        }
      }
      break;
    case kWriteBuffer:
      if (need(1)) {
        uint8_t off = a[0];
        for (size_t i = 1; i < np; ++i) buf_[off++] = a[i];
      }
      break;
    case kReadBuffer:
      if (need(2)) {
        uint8_t off = a[0];
        for (size_t i = 3; i < len; ++i)
          if (rx) rx[i] = buf_[off++];
      }
      break;
    case kSetSleep:
      if (need(1)) {
        cancel_activity();
        sleep_config_ = a[0];
        irq_ = 0;
        update_dio1(now_us);
        set_mode(now_us, Mode::sleep);
        update_busy(now_us);
        busy_us = 0;
      }
      break;
    case kSetStandby:
      busy_us = p_.timing.standby_us;
      if (need(1)) {
        if (a[0] > 1) {
          result = kCmdError;
          break;
        }
        cancel_activity();
        set_mode(now_us, a[0] ? Mode::stdby_xosc : Mode::stdby_rc);
      }
      break;
    case kSetFs:
      busy_us = p_.timing.fs_us;
      cancel_activity();
      set_mode(now_us, Mode::fs);
      break;
    case kSetTx:
      busy_us = p_.timing.tx_us;
      if (need(3)) {
        if (!lora_like || (packet_type_ == PacketType::ranging && !ranging_master())) {
          result = kCmdFailure;
          break;
        }
        start_tx(now_us, timeout_us(a[0], static_cast<uint16_t>((a[1] << 8) | a[2])));
      }
      break;
    case kSetRx:
      busy_us = p_.timing.rx_us;
      if (need(3)) {
        if (!lora_like || (packet_type_ == PacketType::ranging && ranging_master())) {
          result = kCmdFailure;
          break;
        }
        const uint16_t count = static_cast<uint16_t>((a[1] << 8) | a[2]);
        start_rx(now_us, count, timeout_us(a[0], count));
      }
      break;
    case kSetCad:
      busy_us = p_.timing.rx_us;
      if (packet_type_ != PacketType::lora) {
        result = kCmdFailure;
        break;
      }
      {
        cancel_activity();
        static constexpr int kSym[5] = {1, 2, 4, 8, 16};
        const int n = kSym[std::min(cad_symbols_ >> 5, 4)];
        cad_end_us_ = now_us + busy_us +
                      static_cast<uint64_t>(std::llround(n * rf::lora_symbol_time_s(air_params()) * 1e6));
        set_mode(now_us, Mode::rx);
      }
      break;
    case kSetCadParams:
      if (need(1)) cad_symbols_ = a[0];
      break;
    case kSetTxCw:
    case kSetTxPreamble:  // a carrier without a packet: TX until SetStandby (no
                          // TxFrame)
      busy_us = p_.timing.tx_us;
      cancel_activity();
      set_mode(now_us, Mode::tx);
      break;
    case kSetRxDutyCycle:  // not modelled
      result = kCmdFailure;
      break;
    case kSetPacketType:
      if (need(1)) {
        if (a[0] > 4) {
          result = kCmdError;
        } else if (!standby) {
          result = kCmdFailure;
        } else {
          packet_type_ = static_cast<PacketType>(a[0]);
          notify(now_us);
        }
      }
      break;
    case kGetPacketType: {
      const uint8_t t = static_cast<uint8_t>(packet_type_);
      get(&t, 1);
      break;
    }
    case kSetRfFrequency:
      if (need(3)) {
        std::memcpy(rf_, a, 3);
        notify(now_us);
      }
      break;
    case kSetTxParams:
      if (need(2)) {
        if (a[0] > 31) {
          result = kCmdError;
        } else {
          tx_power_ = a[0];
          tx_ramp_ = a[1];
        }
      }
      break;
    case kSetBufferBase:
      if (need(2)) {
        tx_base_ = a[0];
        rx_base_ = a[1];
      }
      break;
    case kSetModulationParams:
      if (need(3)) {
        if (lora_like) {
          const bool ranging = packet_type_ == PacketType::ranging;
          const bool bw_ok = bandwidth_hz(a[1]) > 0 && !(ranging && a[1] == 0x34);
          if (!valid_sf_code(a[0], ranging) || !bw_ok || a[2] < 1 || a[2] > 7) {
            result = kCmdError;
            break;
          }
        }
        std::memcpy(mod_, a, 3);
        notify(now_us);
      }
      break;
    case kSetPacketParams:
      if (need(7)) {
        if (lora_like) {
          const bool ok = (a[0] & 0x0F) != 0 && (a[1] == 0x00 || a[1] == 0x80) &&
                          (a[3] == 0x00 || a[3] == 0x20) && (a[4] == 0x00 || a[4] == 0x40);
          if (!ok) {
            result = kCmdError;
            break;
          }
        }
        std::memcpy(pkt_, a, 7);
      }
      break;
    case kGetRxBufferStatus: {
      const uint8_t d[2] = {rx_len_, rx_base_};
      get(d, 2);
      break;
    }
    case kGetPacketStatus:
      get(pkt_status_, 5);
      break;
    case kGetRssiInst: {
      const uint8_t v = clamp_u8(-2.0 * rssi_inst_dbm_);
      get(&v, 1);
      break;
    }
    case kSetDioIrqParams:
      if (need(8)) {
        irq_mask_ = static_cast<uint16_t>((a[0] << 8) | a[1]);
        for (int i = 0; i < 3; ++i) dio_mask_[i] = static_cast<uint16_t>((a[2 + 2 * i] << 8) | a[3 + 2 * i]);
        update_dio1(now_us);
      }
      break;
    case kGetIrqStatus: {
      const uint8_t d[2] = {static_cast<uint8_t>(irq_ >> 8), static_cast<uint8_t>(irq_)};
      get(d, 2);
      break;
    }
    case kClrIrqStatus:
      if (need(2)) {
        irq_ &= static_cast<uint16_t>(~((a[0] << 8) | a[1]));
        update_dio1(now_us);
      }
      break;
    case kSetRegulatorMode:
      if (need(1)) {
        if (a[0] > 1)
          result = kCmdError;
        else
          regulator_ = a[0];
      }
      break;
    case kSetRangingRole:
      if (need(1)) {
        if (a[0] > 1) {
          result = kCmdError;
        } else {
          ranging_role_ = a[0];
          notify(now_us);
        }
      }
      break;
    case kSetAdvancedRanging:  // stored only: advanced ranging is not modelled
      if (need(1)) advanced_ranging_ = a[0];
      break;
    case kSetSaveContext:
    case kSetAutoTx:
    case kSetAutoFs:
    case kSetLongPreamble:
    case kCalibrate:  // accepted, no effect
      break;
    default:
      result = kCmdError;
      break;
  }
  if (result == kCmdError) ++bad_commands_;
  if (result == kCmdFailure) ++failed_commands_;
  cmd_status_ = result;
  if (busy_us) set_busy_for(now_us, busy_us);
}

uint8_t Sx1280Model::read_reg(uint16_t addr) {
  if (addr >= kRegSize) return 0;
  if (addr >= kRegResult && addr <= kRegResult + 2) {
    if ((regs_[kRegFreeze] & 0x02) == 0) return 0;
    uint32_t v = static_cast<uint32_t>(last_raw_) & 0xFFFFFFu;
    if (((regs_[kRegResultMux] >> 4) & 0x03) != 0)  // not modelled: 0.2 m units, unsigned
      v = static_cast<uint32_t>(std::llround(std::fabs(last_measured_m_) * 5.0)) & 0xFFFFFFu;
    return static_cast<uint8_t>(v >> (8 * (2 - (addr - kRegResult))));
  }
  return regs_[addr];
}

void Sx1280Model::write_reg(uint64_t now_us, uint16_t addr, uint8_t v) {
  (void)now_us;
  if (addr >= kRegSize || read_only(addr)) return;
  regs_[addr] = v;
}

// --- TX / RX / ranging
// --------------------------------------------------------------

void Sx1280Model::start_tx(uint64_t now_us, uint32_t timeout) {
  cancel_activity();
  if (!sf_register_ok()) ++sf_mismatches_;
  const uint64_t start = now_us + p_.timing.tx_us;
  if (packet_type_ == PacketType::ranging) {
    RangingRequest r;
    r.start_us = start;
    r.end_us = start + leg_us();
    r.response_deadline_us =
        r.end_us + p_.timing.ranging_turnaround_us + leg_us() + p_.timing.ranging_window_us;
    if (timeout) r.response_deadline_us = std::min<uint64_t>(r.response_deadline_us, start + timeout);
    r.frequency_hz = frequency_hz();
    r.air = air_params();
    r.power_dbm = tx_power_dbm();
    r.address = request_address();
    r.exchange = ++exchange_seq_;
    master_pending_ = true;
    tx_end_us_ = r.end_us;
    master_deadline_us_ = r.response_deadline_us;
    ++requests_;
    set_mode(now_us, Mode::tx);
    if (request_listener_) request_listener_(r);
    return;
  }
  TxFrame f;
  f.start_us = start;
  f.frequency_hz = frequency_hz();
  f.air = air_params();
  f.iq_inverted = iq_inverted();
  f.sync_word = static_cast<uint16_t>((regs_[kRegSyncWord] << 8) | regs_[kRegSyncWord + 1]);
  f.power_dbm = tx_power_dbm();
  const uint8_t n = pkt_[2];
  f.payload.resize(n);
  for (uint8_t i = 0; i < n; ++i) f.payload[i] = buf_[static_cast<uint8_t>(tx_base_ + i)];
  f.end_us = start + time_on_air_us(f.air, n);
  if (!tx_stuck_) tx_end_us_ = f.end_us;
  if (timeout && start + timeout < f.end_us) rx_timeout_at_ = start + timeout;
  set_mode(now_us, Mode::tx);
  tx_log_.push_back(f);
  if (tx_listener_) tx_listener_(tx_log_.back());
}

void Sx1280Model::start_rx(uint64_t now_us, uint16_t count, uint32_t timeout) {
  cancel_activity();
  if (!sf_register_ok()) ++sf_mismatches_;
  rx_continuous_ = count == 0xFFFF;
  if (!rx_continuous_ && count != 0) rx_timeout_at_ = now_us + p_.timing.rx_us + timeout;
  set_mode(now_us, Mode::rx);
}

// FEI (SEM GetFrequencyError): f_err = 1.55 * FEI / (1600 / BW[kHz]), 20-bit
// two's complement in 0x0954 (bits 19:16) .. 0x0956.
void Sx1280Model::set_fei(double freq_error_hz) {
  const double bw_khz = bandwidth_hz(mod_[1]) / 1e3;
  long fei = bw_khz > 0 ? std::lround(freq_error_hz * (1600.0 / bw_khz) / 1.55) : 0;
  fei = std::clamp(fei, -524288L, 524287L);
  const uint32_t raw = static_cast<uint32_t>(fei) & 0xFFFFFu;
  regs_[kRegFei] = static_cast<uint8_t>(raw >> 16);
  regs_[kRegFei + 1] = static_cast<uint8_t>(raw >> 8);
  regs_[kRegFei + 2] = static_cast<uint8_t>(raw);
}

void Sx1280Model::notify_preamble(uint64_t now_us) {
  advance_to(now_us);
  if (in_reset_ || mode_ != Mode::rx || packet_type_ != PacketType::lora || cad_end_us_ != kNoEvent) return;
  rx_timeout_at_ = kNoEvent;
  raise(now_us, kIrqPreambleDetected);
}

bool Sx1280Model::deliver(uint64_t now_us, const uint8_t *bytes, size_t len, double rssi_dbm, double snr_db,
                          bool crc_ok, double freq_error_hz) {
  advance_to(now_us);
  if (in_reset_ || mode_ != Mode::rx || packet_type_ != PacketType::lora || cad_end_us_ != kNoEvent ||
      bytes == nullptr || len == 0 || len > 255) {
    ++missed_;
    return false;
  }
  for (size_t i = 0; i < len; ++i) buf_[static_cast<uint8_t>(rx_base_ + i)] = bytes[i];
  rx_len_ = static_cast<uint8_t>(len);
  std::memset(pkt_status_, 0, sizeof pkt_status_);
  pkt_status_[0] = clamp_u8(-2.0 * rssi_dbm);
  pkt_status_[1] =
      static_cast<uint8_t>(static_cast<int8_t>(std::clamp(std::lround(snr_db * 4.0), -128L, 127L)));
  set_fei(freq_error_hz);
  if (!rx_continuous_) {
    rx_timeout_at_ = kNoEvent;
    set_mode(now_us, Mode::stdby_rc);
  }
  cmd_status_ = kCmdDataAvailable;
  raise(now_us, static_cast<uint16_t>(kIrqHeaderValid | kIrqRxDone | (crc_ok ? 0 : kIrqCrcError)));
  return true;
}

Sx1280Model::SlaveOutcome Sx1280Model::ranging_request_arrived(uint64_t now_us, const RangingRequest &req,
                                                               double snr_db, double rssi_dbm) {
  advance_to(now_us);
  const RxState s = rx_state();
  const bool match = s.listening && s.ranging_slave && slave_resp_end_us_ == kNoEvent &&
                     s.spreading_factor == req.air.spreading_factor &&
                     std::fabs(s.bandwidth_hz - req.air.bandwidth_hz) < 1.0 &&
                     std::llabs(static_cast<long long>(s.frequency_hz) - req.frequency_hz) < 50000;
  if (!match) {
    ++missed_;
    return SlaveOutcome::not_listening;
  }
  const int w = address_width_bits();
  const uint32_t mask = w >= 32 ? 0xFFFFFFFFu : ((1u << w) - 1u);
  if (((req.address ^ slave_address()) & mask) != 0) {
    ++slave_discards_;
    raise(now_us, kIrqSlaveDiscard);
    return SlaveOutcome::discarded;
  }
  regs_[kRegRangingRssi] = clamp_u8(-2.0 * rssi_dbm);
  (void)snr_db;
  rx_timeout_at_ = kNoEvent;
  RangingResponse r;
  r.start_us = now_us + p_.timing.ranging_turnaround_us;
  r.end_us = r.start_us + leg_us();
  r.frequency_hz = frequency_hz();
  r.air = air_params();
  r.power_dbm = tx_power_dbm();
  r.address = req.address;
  slave_resp_end_us_ = r.end_us;
  last_response_end_us_ = r.end_us;
  raise(now_us, kIrqSlaveRequestValid);
  set_mode(now_us, Mode::tx);
  if (response_listener_) response_listener_(r);
  return SlaveOutcome::answered;
}

bool Sx1280Model::ranging_answer(uint64_t now_us, const RangingAnswer &ans) {
  // Events strictly before now first, so an answer exactly at the deadline
  // counts.
  if (now_us > 0) advance_to(now_us - 1);
  if (!master_pending_ || now_us > master_deadline_us_ || tx_end_us_ != kNoEvent) return false;
  const rf::LoraAirParams air = air_params();
  const double sigma =
      ranging_sigma_m(p_.noise, air.spreading_factor, air.bandwidth_hz, ans.snr_master_db, ans.snr_slave_db);
  last_measured_m_ = p_.range_scale * ans.distance_m + p_.range_offset_m + sigma * gaussian();
  const double lsb = ranging_lsb_m(air.bandwidth_hz);
  last_raw_ = static_cast<int32_t>(std::clamp(std::llround(last_measured_m_ / lsb), -8388608LL, 8388607LL));
  regs_[kRegRangingRssi] = clamp_u8(-2.0 * ans.rssi_dbm);
  set_fei(ans.freq_error_hz);
  master_pending_ = false;
  master_deadline_us_ = kNoEvent;
  ++results_;
  advance_to(now_us);
  set_mode(now_us, Mode::stdby_rc);
  raise(now_us, kIrqMasterResultValid);
  return true;
}

}  // namespace swarmsat::sim
