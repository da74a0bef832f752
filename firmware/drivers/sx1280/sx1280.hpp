// Semtech SX1280 2.4 GHz LoRa transceiver with two-way ranging (S-band
// crosslink, issue 7 item 2) over hal::SpiDevice, with its NRESET, BUSY and
// DIO1 lines as hal::GpioPins. docs/sx1280.md.
//
// Nothing here waits unboundedly or spins (DESIGN.md §3, §5):
//  - every command is sent with SpiDevice::transfer_when(BUSY, low, bound):
//    a BUSY that does not fall is a `timeout` status, counted in
//    busy_timeouts, and the command is not sent (any other failure of that
//    call counts in spi_errors);
//  - a fixed sequence (start_tx, start_rx, start_ranging, configure and
//    restore, the ranging result) is collected in a small batch and sent as
//    one SpiDevice::transfer_each_when (one request on the simulator bus);
//    each transaction's status byte is checked as a single command's is;
//  - after sleep the first transaction only wakes the chip, then BUSY is
//    waited for (bounded) as above;
//  - TX, RX and ranging are split: start_*() programs the chip and returns;
//    the caller's task waits for dio1_event() (or the deadline given by the
//    driver) and then calls finish_tx() / read_packet() / finish_ranging(),
//    which return `busy` when woken before anything happened.
// Errors are values; every error path raises a counter in counters().
//
// Ranging converts only the raw 24-bit result (never the filtered modes):
//   metres = raw * 150 / (2^12 * BW[MHz])            (SEM, RL, MH)
// with the AN1200.29 Rx/Tx delay calibration written for the SF/BW in use,
// or a per-unit override. After an exchange the LoRa packet configuration is
// restored (finish_ranging / abort_ranging).
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "hal/spi.hpp"

namespace swarmsat::drivers {

// The SetModulationParams LoRa bandwidth codes (hardware-facts §1.4).
enum class Sx1280Bandwidth : uint8_t {
  bw203 = 0x34,   // 203.125 kHz (not for ranging)
  bw406 = 0x26,   // 406.25 kHz
  bw812 = 0x18,   // 812.5 kHz (the datasheet's "BW 800")
  bw1625 = 0x0A,  // 1625 kHz ("BW 1600")
};

// Bandwidth in Hz; 0 for a value outside the enum.
constexpr uint32_t sx1280_bandwidth_hz(Sx1280Bandwidth bw) {
  switch (bw) {
    case Sx1280Bandwidth::bw203:
      return 203125;
    case Sx1280Bandwidth::bw406:
      return 406250;
    case Sx1280Bandwidth::bw812:
      return 812500;
    case Sx1280Bandwidth::bw1625:
      return 1625000;
  }
  return 0;
}

struct Sx1280LoraConfig {
  uint32_t frequency_hz = 2400000000;  // 2400..2500 MHz
  uint8_t spreading_factor = 5;        // 5..12
  Sx1280Bandwidth bandwidth = Sx1280Bandwidth::bw1625;
  uint8_t coding_rate = 1;         // 4/(4+cr): 1..4 (long interleaving not supported)
  uint16_t preamble_symbols = 12;  // mant * 2^exp, mant 1..15; at most 960
  bool crc = true;
  bool invert_iq = false;
  int8_t power_dbm = 13;           // -18..+13 at the chip's pin
  uint8_t ramp_code = 0xE0;        // SetTxParams ramp time: 0xE0 = 20 us (RL, MH)
  bool dcdc = true;                // SetRegulatorMode(DC-DC), as RL and MH
  int8_t external_pa_gain_db = 0;  // reported only (a PA after the chip)
  // A missing TxDone is declared after ToA + max(tx_margin_us, ToA / 8).
  uint32_t tx_margin_us = 5000;

  friend constexpr bool operator==(const Sx1280LoraConfig&, const Sx1280LoraConfig&) = default;
};

// The crosslink at the full LoRa rate: SF5, 1625 kHz, CR 4/5: an uncoded
// symbol rate of SF * BW / 2^SF = 253.9 kb/s, 203.1 kb/s of payload bits
// after the 4/5 code (docs/sx1280.md: the price is sensitivity).
constexpr Sx1280LoraConfig sx1280_crosslink_config() { return Sx1280LoraConfig{}; }

struct Sx1280RangingConfig {
  uint32_t frequency_hz = 2400000000;
  uint8_t spreading_factor = 10;                       // 5..10
  Sx1280Bandwidth bandwidth = Sx1280Bandwidth::bw812;  // 406, 812 or 1625 kHz
  uint8_t coding_rate = 1;  // the V-R3x paper's "CR 4/4" is not an SX1280 code: 4/5
  uint16_t preamble_symbols = 12;
  int8_t power_dbm = 13;
  // Master: the address it asks for; slave: its own address. Compared by
  // the slave in the low `address_bits` bits (8, 16, 24 or 32).
  uint32_t address = 0;
  uint8_t address_bits = 32;
  // Added to the exchange's two legs for the driver's own deadline (the
  // chip's RangingMasterTimeout normally comes first).
  uint32_t margin_us = 10000;

  friend constexpr bool operator==(const Sx1280RangingConfig&, const Sx1280RangingConfig&) = default;
};

// V-R3x terrestrial ranging (seeds/vr3x-mission.txt, ridge test): 2400 MHz,
// SF10, BW "800 kHz" = 812.5 kHz, +13 dBm.
constexpr Sx1280RangingConfig sx1280_ranging_config(uint32_t address = 0) {
  Sx1280RangingConfig c{};
  c.address = address;
  return c;
}

struct Sx1280Counters {
  uint32_t spi_errors = 0;          // a transfer returned an error
  uint32_t busy_timeouts = 0;       // BUSY did not fall within its bound
  uint32_t bad_status = 0;          // status byte 0x00 / 0xFF (no chip answering)
  uint32_t command_errors = 0;      // a command reported status 4 or 5
  uint32_t version_mismatches = 0;  // no "SX1280" at 0x01F0
  uint32_t mode_errors = 0;         // packet type / mode read-back differs
  uint32_t config_rejected = 0;     // parameters out of range
  uint32_t not_ready = 0;           // a call in the wrong state
  uint32_t bad_length = 0;
  uint32_t wakeups = 0;
  uint32_t tx_started = 0, tx_done = 0, tx_timeouts = 0, tx_early_wakes = 0, tx_busy = 0;
  uint32_t rx_started = 0, rx_packets = 0, crc_errors = 0, rx_timeouts = 0, rx_not_ready = 0;
  uint32_t rx_overflows = 0;
  uint32_t ranging_started = 0;
  uint32_t ranging_results = 0;
  uint32_t ranging_timeouts = 0;         // RangingMasterTimeout / slave RX timeout
  uint32_t ranging_deadline_misses = 0;  // nothing from the chip by the driver's deadline
  uint32_t ranging_early_wakes = 0;
  uint32_t slave_responses = 0;
  uint32_t slave_discards = 0;  // requests for another address
  uint32_t restore_errors = 0;  // the LoRa configuration could not be restored
};

struct Sx1280Packet {
  size_t length = 0;
  float rssi_dbm = 0;         // -rssiSync / 2
  float snr_db = 0;           // int8 / 4
  int32_t freq_error_hz = 0;  // FEI: 1.55 * v / (1600 / BW[kHz])
  uint8_t raw_rssi = 0;
  int8_t raw_snr = 0;
};

struct Sx1280RangingResult {
  int32_t raw = 0;            // the 24-bit result, sign-extended
  int32_t distance_mm = 0;    // raw converted for the bandwidth (uncalibrated)
  float rssi_dbm = 0;         // register 0x0964: -v/2
  int32_t freq_error_hz = 0;  // FEI after the exchange
  uint16_t calibration = 0;   // the Rx/Tx delay value that was programmed
  uint8_t spreading_factor = 0;
  Sx1280Bandwidth bandwidth = Sx1280Bandwidth::bw812;
};

enum class Sx1280State : uint8_t {
  off,
  standby,
  sleep,
  tx,
  rx_single,
  rx_continuous,
  ranging_master,
  ranging_slave
};

class Sx1280 {
 public:
  // Bounds of the BUSY waits, in microseconds.
  static constexpr uint32_t kBusyTimeoutUs = 10000;  // any command (the longest, SetTx, ~0.1 ms)
  static constexpr uint32_t kBootTimeoutUs = 50000;  // after NRESET release
  static constexpr uint32_t kWakeTimeoutUs = 10000;  // sleep -> STDBY_RC
  static constexpr uint32_t kResetLowUs = 1000;      // NRESET pulse (RL 1 ms)

  Sx1280(hal::SpiDevice& spi, hal::GpioPin& reset, hal::GpioPin& busy, hal::GpioPin& dio1, hal::Clock& clock)
      : spi_(spi), reset_(reset), busy_(busy), dio1_(dio1), clock_(clock) {}

  // Reset pulse, BUSY low (bounded), status and "SX1280" version check
  // (no_device otherwise), standby, regulator, configure().
  Status init(const Sx1280LoraConfig& cfg);
  // LoRa packet configuration; leaves the chip in STDBY_RC. invalid_argument
  // (nothing written) for parameters out of range.
  Status configure(const Sx1280LoraConfig& cfg);
  static bool config_valid(const Sx1280LoraConfig& cfg);
  static bool ranging_config_valid(const Sx1280RangingConfig& rc);

  Status standby();
  // Sleep with the configuration retained; the next call wakes the chip.
  Status sleep();

  // --- LoRa TX --------------------------------------------------------------
  // Returns the time on air in microseconds.
  Result<uint32_t> start_tx(const uint8_t* data, size_t len);
  // ok (TxDone), busy (woken early, wait again until tx_deadline_us()), or
  // timeout (no TxDone by the deadline; back to standby).
  Status finish_tx();
  uint64_t tx_deadline_us() const { return deadline_us_; }

  // --- LoRa RX --------------------------------------------------------------
  // timeout_us 0: continuous; else a single reception with the chip's
  // RX timeout (RxTxTimeout on DIO1).
  Status start_rx(uint32_t timeout_us);
  // The caller's bound for a single reception: the timeout plus the longest
  // packet (255 bytes) plus the TX margin.
  uint64_t rx_deadline_us() const { return deadline_us_; }
  // ok, busy (nothing yet), timeout, crc_error, overflow (longer than cap;
  // dropped). Reads RSSI, SNR and the frequency error.
  Result<Sx1280Packet> read_packet(uint8_t* buf, size_t cap);

  // --- ranging --------------------------------------------------------------
  // Master: one exchange with the slave at rc.address. The caller waits for
  // dio1_event() until ranging_deadline_us(), then finish_ranging().
  Status start_ranging_master(const Sx1280RangingConfig& rc);
  // Slave: answer one request for rc.address within timeout_us (> 0).
  Status start_ranging_slave(const Sx1280RangingConfig& rc, uint32_t timeout_us);
  uint64_t ranging_deadline_us() const { return deadline_us_; }
  // Master: the result (ok), timeout (RangingMasterTimeout or the driver's
  // deadline), busy (woken early). Slave: ok with raw = 0 once it responded,
  // timeout, busy (nothing yet, or a request for another address). On every
  // outcome but busy the LoRa configuration is restored.
  Result<Sx1280RangingResult> finish_ranging();
  // Ends an exchange at once and restores the LoRa configuration.
  Status abort_ranging();

  // Calibration (Rx/Tx delay, register 0x092C/0x092D): AN1200.29's table
  // per SF (5..10) and ranging bandwidth, unless a per-unit override is set.
  static uint16_t an1200_29_calibration(uint8_t sf, Sx1280Bandwidth bw);
  Status set_calibration_override(uint8_t sf, Sx1280Bandwidth bw, uint16_t value);
  void clear_calibration_overrides();
  uint16_t calibration(uint8_t sf, Sx1280Bandwidth bw) const;

  // --- conversions ----------------------------------------------------------
  static uint32_t rf_from_hz(uint32_t hz);
  static int32_t sign_extend24(uint32_t v);
  // Millimetres, rounded: raw * 150e3 / (4.096 * BW[kHz]) = raw * 146484375 / (4 BW[Hz]).
  static int32_t raw_to_mm(int32_t raw, Sx1280Bandwidth bw);
  static int32_t freq_error_hz(uint32_t fei_raw20, Sx1280Bandwidth bw);
  // SX1280 LoRa time on air (hardware-facts §2, the Semtech form), exact to
  // the rounded microsecond, integer only.
  static uint32_t time_on_air_us(uint8_t sf, Sx1280Bandwidth bw, uint8_t cr, uint16_t preamble, bool crc,
                                 size_t payload_len);

  hal::EventMask dio1_event() const { return dio1_.edge_event(); }
  Sx1280State state() const { return state_; }
  const Sx1280LoraConfig& config() const { return cfg_; }
  const Sx1280Counters& counters() const { return counters_; }
  uint8_t last_status() const { return last_status_; }
  int reported_tx_power_dbm() const { return cfg_.power_dbm + cfg_.external_pa_gain_db; }

 private:
  Status transact(const uint8_t* tx, uint8_t* rx, size_t len);
  Status check_status(uint8_t st);
  // Between begin_batch() and end_batch() transact() and the helpers queue
  // their transactions (ok; a read's result lands in `out` at the flush) and
  // a full batch is flushed on the way. end_batch(s) flushes when s is ok,
  // else drops the rest, and returns the first failure.
  void begin_batch();
  Status end_batch(Status s);
  Status queue(size_t len, uint8_t* out, size_t out_off, size_t out_n);
  Status flush_batch();
  Status command(uint8_t op, const uint8_t* params, size_t n);
  Status command1(uint8_t op, uint8_t p) { return command(op, &p, 1); }
  Status read_command(uint8_t op, uint8_t* out, size_t n);
  Status write_regs(uint16_t addr, const uint8_t* data, size_t n);
  Status write_reg(uint16_t addr, uint8_t v) { return write_regs(addr, &v, 1); }
  Status read_regs(uint16_t addr, uint8_t* out, size_t n);
  Status wait_busy(uint32_t timeout_us);
  Status wake();
  Status delay_us(uint32_t us, bool reset_level);
  Status set_irq(uint16_t mask, uint16_t dio1);
  Status clear_irq();
  Result<uint16_t> irq_status();
  Status set_timeout_cmd(uint8_t op, uint32_t timeout_us, bool continuous);
  Status modem(uint8_t type, uint8_t sf, Sx1280Bandwidth bw, uint8_t cr, uint16_t preamble, uint8_t payload,
               bool crc, bool invert_iq, uint32_t freq, int8_t power);
  Status packet_params(uint16_t preamble, uint8_t payload, bool crc, bool invert_iq);
  Status start_ranging(const Sx1280RangingConfig& rc, bool master, uint32_t timeout_us);
  bool in_flight() const {
    return state_ == Sx1280State::tx || state_ == Sx1280State::ranging_master ||
           state_ == Sx1280State::ranging_slave;
  }
  Status restore();
  Status fail_ranging(Status s);
  bool ready(bool count = true);

  hal::SpiDevice& spi_;
  hal::GpioPin& reset_;
  hal::GpioPin& busy_;
  hal::GpioPin& dio1_;
  hal::Clock& clock_;
  Sx1280LoraConfig cfg_{};
  Sx1280RangingConfig rcfg_{};
  Sx1280Counters counters_{};
  Sx1280State state_ = Sx1280State::off;
  bool asleep_ = false;
  uint8_t last_status_ = 0;
  uint64_t deadline_us_ = 0;
  uint16_t overrides_[3][6] = {};  // 0 = use the table
  uint8_t buf_[4 + 256] = {};      // one SPI transaction: opcode, address / offset, NOP, data
  static constexpr size_t kBatchMax = 16;     // start_ranging (master) is 15 transactions
  static constexpr size_t kBatchBytes = 320;  // start_tx with a 255-byte packet: 283
  struct Queued {
    uint16_t off = 0, len = 0;
    uint8_t* out = nullptr;  // a read's destination, bytes [out_off, out_off + out_n) of the answer
    uint16_t out_off = 0, out_n = 0;
  };
  bool batch_open_ = false;
  size_t batch_count_ = 0, batch_used_ = 0;
  Queued batch_[kBatchMax] = {};
  hal::SpiTransaction batch_tx_[kBatchMax] = {};
  uint8_t batch_bytes_[kBatchBytes] = {};
};

}  // namespace swarmsat::drivers
