// Semtech SX1276 LoRa transceiver (UHF 915 MHz ground link, issue 4) over
// hal::SpiDevice, with its RESET and DIO0 lines as hal::GpioPins.
//
// Nothing here waits unboundedly or spins (DESIGN.md §3, §5):
//  - the reset pulse and the boot delay are bounded GpioPin::wait_level()
//    calls on the RESET line (a wait for a level that does not come is a
//    sleep of exactly its timeout, in simulated time on the host);
//  - TX and RX are split: start_tx()/start_rx() program the chip and return;
//    the caller's task waits for dio0_event() (or its timeout, see
//    tx_timeout_us()) and then calls finish_tx()/read_packet().
//    poll_tx_done() is the one bounded blocking helper, for self-tests.
// Every error path raises a counter in counters().
//
// Explicit header only (so SF7..SF12; SF6 would need implicit header).
// RegFifoTxBaseAddr = RegFifoRxBaseAddr = 0: the 256-byte FIFO serves one
// direction at a time, as the chip is half-duplex anyway.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/comms/lora_airtime.hpp"
#include "firmware/core/result.hpp"
#include "hal/clock.hpp"
#include "hal/gpio.hpp"
#include "hal/spi.hpp"

namespace swarmsat::drivers {

enum class Sx1276PaOutput : uint8_t {
  pa_boost,  // +2..+17 dBm, +18..+20 dBm with RegPaDac 0x87 (RFM95W/RFM98PW wiring)
  rfo,       // 0..+15 dBm on the RFO pin
};
enum class Sx1276Ldro : uint8_t { automatic, on, off };  // automatic: on when Tsym > 16 ms

struct Sx1276Config {
  uint32_t frequency_hz = 915600000;  // 137..1020 MHz
  uint8_t spreading_factor = 7;       // 7..12
  comms::LoraBandwidth bandwidth = comms::LoraBandwidth::bw500;
  uint8_t coding_rate = 4;            // 4/(4+cr): 1..4 (4 = 4/8)
  uint16_t preamble_symbols = 8;      // >= 6
  bool crc = true;
  Sx1276Ldro ldro = Sx1276Ldro::automatic;
  uint8_t sync_word = 0x12;
  Sx1276PaOutput pa_output = Sx1276PaOutput::pa_boost;
  int8_t power_dbm = 20;  // at the chip's pin
  // An external PA after the chip (V-R3x flew ~1 W): it does not change what
  // the chip is programmed to; it only adds to the reported radiated power.
  int8_t external_pa_gain_db = 0;
  // Added to ToA for the TX timeout (the caller's wait): a missing TxDone
  // is declared after ToA + max(tx_margin_us, ToA / 8).
  uint32_t tx_margin_us = 10000;

  friend constexpr bool operator==(const Sx1276Config&, const Sx1276Config&) = default;
};

// The beacon configuration of DESIGN.md §7 (V-R3x): 915.6 MHz, SF7, BW 500
// kHz, CR 4/8, preamble 8, CRC on, +20 dBm on PA_BOOST.
constexpr Sx1276Config sx1276_beacon_config() { return Sx1276Config{}; }

// The bulk downlink's high-rate setting (docs/formats/downlink.md): the
// beacon's carrier, SF and bandwidth with CR 4/5, 21.9 kb/s raw. A ground
// receiver set up for the beacon hears it unchanged (the explicit header
// carries the coding rate). V-R3x reached 37.5 kb/s with SF6, which needs
// implicit-header mode (not supported by this driver yet).
constexpr Sx1276Config sx1276_downlink_config() {
  Sx1276Config c{};
  c.coding_rate = 1;
  return c;
}

struct Sx1276Counters {
  uint32_t spi_errors = 0;          // a transfer returned an error
  uint32_t version_mismatches = 0;  // RegVersion != 0x12 at init
  uint32_t mode_errors = 0;         // LoRa mode did not stick / config read-back differs
  uint32_t config_rejected = 0;     // configure() with parameters out of range
  uint32_t not_ready = 0;           // a call before a successful init()
  uint32_t bad_length = 0;          // start_tx with 0 or > 255 bytes
  uint32_t tx_started = 0;
  uint32_t tx_done = 0;
  uint32_t tx_timeouts = 0;         // no TxDone within ToA + margin
  uint32_t tx_early_wakes = 0;      // finish_tx before TxDone and before the deadline
  uint32_t tx_busy = 0;             // start_tx while a TX is in flight
  uint32_t rx_started = 0;
  uint32_t rx_packets = 0;
  uint32_t crc_errors = 0;          // PayloadCrcError
  uint32_t rx_timeouts = 0;         // RxTimeout (single reception)
  uint32_t rx_not_ready = 0;        // read_packet without RxDone
  uint32_t rx_overflows = 0;        // packet longer than the caller's buffer (dropped)
};

struct Sx1276Packet {
  size_t length = 0;
  float rssi_dbm = 0;       // packet strength, datasheet §5.5.5 (HF/LF offset)
  float snr_db = 0;         // RegPktSnrValue / 4
  int32_t freq_error_hz = 0;  // FEI: FreqError * 2^24 / Fxtal * BW[kHz] / 500
  uint8_t raw_snr = 0;      // register values, for telemetry
  uint8_t raw_rssi = 0;
};

enum class Sx1276State : uint8_t { off, standby, tx, rx_continuous, rx_single };

class Sx1276 {
 public:
  // `reset` drives the chip's NRESET, `dio0` is its DIO0 line (configured
  // here as an input with a rising-edge event).
  Sx1276(hal::SpiDevice& spi, hal::GpioPin& reset, hal::GpioPin& dio0, hal::Clock& clock)
      : spi_(spi), reset_(reset), dio0_(dio0), clock_(clock) {}

  // Reset pulse (>= 100 us low, release, >= 5 ms), RegVersion check
  // (no_device otherwise), sleep -> LoRa sleep, configure(), standby.
  Status init(const Sx1276Config& cfg);
  // Applies a configuration (leaves the chip in standby). invalid_argument
  // for parameters out of range, and nothing is written then.
  Status configure(const Sx1276Config& cfg);
  static bool config_valid(const Sx1276Config& cfg);

  // --- TX: start, then finish_tx() after the DIO0 event or its timeout ------
  // Returns the expected time on air in microseconds.
  Result<uint32_t> start_tx(const uint8_t* data, size_t len);
  // ok (TxDone seen, flags cleared, standby), busy (woken before TxDone and
  // before the deadline: wait again), or timeout (no TxDone by the deadline:
  // the chip is put back in standby).
  Status finish_tx();
  // How long the caller should wait for DIO0 after start_tx (ToA + margin).
  uint32_t tx_timeout_us() const { return tx_timeout_us_; }
  uint64_t tx_deadline_us() const { return tx_start_us_ + tx_timeout_us_; }
  // What is left of that wait at now_us (at least 1 us): for a task woken
  // before TxDone that must wait again, never past the deadline.
  uint32_t tx_wait_left_us(uint64_t now_us) const {
    const uint64_t d = tx_deadline_us();
    return d > now_us ? static_cast<uint32_t>(d - now_us) : 1;
  }
  // Bounded blocking variant for self-tests: waits for DIO0 at most until
  // the deadline, then finish_tx().
  Status poll_tx_done();

  // --- RX --------------------------------------------------------------------
  // Continuous, or single with a window of `symbol_timeout` symbols (4..1023).
  Status start_rx_continuous();
  Status start_rx_single(uint16_t symbol_timeout);
  // How long a single reception may last: the symbol timeout plus the
  // longest packet this configuration can carry (255 bytes). The RxTimeout
  // IRQ is on DIO1, which is not wired: the caller waits on DIO0 for this
  // long, then calls read_packet(), which reports the timeout.
  uint32_t rx_single_window_us() const { return rx_window_us_; }
  // After DIO0 (RxDone): copies the packet into buf and returns its
  // metadata. crc_error (counted), timeout (RxTimeout in single mode), busy
  // (no packet yet), overflow (longer than cap: dropped and counted).
  Result<Sx1276Packet> read_packet(uint8_t* buf, size_t cap);

  Status standby();
  Status sleep();

  hal::EventMask dio0_event() const { return dio0_.edge_event(); }
  Sx1276State state() const { return state_; }
  const Sx1276Config& config() const { return cfg_; }
  const Sx1276Counters& counters() const { return counters_; }
  bool low_data_rate_optimize() const { return ldro_; }
  comms::LoraAirtimeParams airtime_params() const;
  // Chip output plus the external PA's gain.
  int reported_tx_power_dbm() const { return cfg_.power_dbm + cfg_.external_pa_gain_db; }

  // Conversions of the chip's registers (datasheet §4.1.4, §4.1.5, §5.5.5).
  static uint32_t frf_from_hz(uint32_t hz);
  static int32_t freq_error_hz(uint32_t fei_raw20, comms::LoraBandwidth bw);
  static float packet_rssi_dbm(uint8_t pkt_rssi, int8_t pkt_snr, uint32_t frequency_hz);

 private:
  Status write_reg(uint8_t addr, uint8_t value);
  Status read_reg(uint8_t addr, uint8_t& value);
  Status write_burst(uint8_t addr, const uint8_t* data, size_t len);
  Status read_burst(uint8_t addr, uint8_t* data, size_t len);
  Status set_mode(uint8_t mode);
  Status start_rx(uint8_t mode, uint16_t symbol_timeout);
  Status delay_us(uint32_t us, bool reset_level);
  Status count_spi(Status s);

  hal::SpiDevice& spi_;
  hal::GpioPin& reset_;
  hal::GpioPin& dio0_;
  hal::Clock& clock_;
  Sx1276Config cfg_{};
  Sx1276Counters counters_{};
  Sx1276State state_ = Sx1276State::off;
  bool ldro_ = false;
  uint8_t op_base_ = 0x80;  // LongRangeMode | LowFrequencyModeOn for the band
  uint64_t tx_start_us_ = 0;
  uint32_t tx_timeout_us_ = 0;
  uint32_t rx_window_us_ = 0;
  uint8_t buf_[1 + 256] = {};  // one SPI burst: address byte + FIFO
};

}  // namespace swarmsat::drivers
