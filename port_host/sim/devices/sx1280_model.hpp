// Semtech SX1280 (2.4 GHz LoRa + ranging) at the SPI command level, so the
// real firmware driver runs against it (issue 7, item 1). docs/sx1280.md.
//
// SPI (hardware-facts.md §1.1): every transaction is an opcode and its
// parameters; MISO carries the status byte on the opcode byte (and on the
// address / NOP bytes); Get* commands return their data after one NOP byte,
// ReadRegister after opcode + 2 address bytes + NOP (data at MISO[4]),
// ReadBuffer after opcode + offset + NOP (data at MISO[3]). The status byte
// is the one the chip had when the transaction began (mode in bits 7:5, the
// previous command's or event's status in bits 4:2, bit 0 reads 1 as on the
// parts seen in the wild; drivers must not rely on bits 1:0).
//
// BUSY: high while a command is processed (a per-command time in simulated
// time, Timing below), during sleep, in reset and during boot. A command
// clocked while BUSY is high is ignored and counted (busy_violations()); a
// transaction while asleep only wakes the chip (BUSY stays high for the
// wake-up time, the command is not executed, counted in wakeups()).
//
// Modelled: modes SLEEP / STDBY_RC / STDBY_XOSC / FS / RX / TX, sleep with
// and without retention, packet types LoRa and Ranging (GFSK/FLRC/BLE are
// stored, TX/RX in them fail with status 5), SetRfFrequency, SetTxParams,
// SetBufferBaseAddress, Set{Modulation,Packet}Params (LoRa encodings of §1.4;
// bad codes: status 4), the 256-byte data buffer, the register file
// (0x0000..0x0FFF, version string at 0x01F0), IRQs with SetDioIrqParams'
// irqMask and DIO1 mask (DIO2/3 masks stored), ClrIrqStatus, GetPacketStatus
// / GetRxBufferStatus / GetRssiInst, the frequency error indicator
// (0x0954..0x0956), LoRa TX with its time on air, RX single / with timeout /
// continuous, CAD (never detects), and two-way ranging:
//  - master: SetTx in packet type Ranging with role master emits a
//    RangingRequest through its listener; the owner (the RF world, or a test)
//    answers with ranging_answer() (true distance, SNRs) before the request's
//    response deadline, or does not (RangingMasterTimeout at the deadline).
//    The raw 24-bit result (0x0961..0x0963) is
//       raw = round((scale * d + offset_m + sigma * N(0,1)) / lsb(BW))
//    with the unit's affine error (Params) and sigma from ranging_sigma_m();
//    it reads correctly only with 0x097F bit 1 set and the result mux
//    (0x0924 bits 5:4) on raw; other result types are not modelled.
//  - slave: ranging_request_arrived() answers a request whose address
//    matches the slave address in the width of 0x0931 bits 7:6
//    (RangingSlaveRequestValid, then RangingSlaveResponseDone after the
//    turnaround and the response's time on air), or discards it
//    (RangingSlaveRequestDiscard).
// The owner advances the model (advance_to) to next_event_us() and hears
// BUSY and DIO1 through listeners; received packets arrive via deliver().
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "port_host/sim/devices/device_model.hpp"
#include "port_host/sim/rf/lora_airtime.hpp"

namespace swarmsat::sim {

class Sx1280Model final : public SpiModel, public TimedModel {
 public:
  enum class Mode : uint8_t { sleep = 0, stdby_rc = 2, stdby_xosc = 3, fs = 4, rx = 5, tx = 6 };
  enum class PacketType : uint8_t { gfsk = 0, lora = 1, ranging = 2, flrc = 3, ble = 4 };

  // BUSY-high times in microseconds. The SX1280 datasheet's switching
  // table was not available; the defaults follow the SX126x-class sub-GHz
  // radio table (STM32WL RM0453 table 33) and the drivers' waits
  // (docs/sx1280.md).
  struct Timing {
    uint32_t command_us = 5;               // configuration and read commands
    uint32_t standby_us = 30;              // SetStandby
    uint32_t fs_us = 50;                   // SetFs (PLL lock)
    uint32_t tx_us = 125;                  // SetTx: BUSY falls when the preamble starts
    uint32_t rx_us = 85;                   // SetRx / SetCad: BUSY falls when the receiver is ready
    uint32_t wake_retention_us = 340;      // sleep -> STDBY_RC with data RAM kept
    uint32_t wake_cold_us = 1200;          // sleep -> STDBY_RC without retention
    uint32_t boot_us = 1500;               // NRESET release -> STDBY_RC
    uint32_t ranging_turnaround_us = 150;  // slave: request end -> response start
    // Master: how long after its request ends it waits for the response
    // beyond the response's own time on air (round trip + turnaround).
    uint32_t ranging_window_us = 4000;
  };

  // Raw ranging noise: sigma^2 = floor^2 + thermal^2 with
  //   floor   = floor_m_at_1625 * 1625 kHz / BW
  //   thermal = impl_factor * (c/2) * sqrt(st_m^2 + st_s^2),
  //   st_x    = sqrt(3) / (pi * BW * sqrt(2 * snr_x * 2^SF))  (snr linear)
  // i.e. the Cramér-Rao bound of a time of arrival for a linear chirp
  // (rms bandwidth BW/sqrt(12)) with symbol energy-to-noise snr*2^SF, per
  // leg, two legs, times an implementation factor. docs/sx1280.md.
  struct RangingNoise {
    double floor_m_at_1625 = 1.0;
    double impl_factor = 3.0;
    // >= 0: the 1-sigma in metres whatever the SF, BW and SNR (a scenario's
    // sband.ranging_noise_m, e.g. the V-R3x paper's 0.5 m); < 0: the law above.
    double fixed_sigma_m = -1.0;
  };

  struct Params {
    uint64_t seed = 1;
    // Per-unit affine error of the master's result: scale * d + offset.
    double range_scale = 1.0;
    double range_offset_m = 0.0;
    RangingNoise noise{};
    Timing timing{};
  };

  // A LoRa transmission as the RF channel needs it.
  struct TxFrame {
    uint64_t start_us = 0;
    uint64_t end_us = 0;
    uint32_t frequency_hz = 0;
    rf::LoraAirParams air;  // SF, BW (Hz), CR 1..4, preamble, header, CRC
    bool iq_inverted = false;
    uint16_t sync_word = 0;  // registers 0x0944/0x0945
    double power_dbm = 0;    // at the chip's pin, -18 + SetTxParams power
    std::vector<uint8_t> payload;
  };

  // A ranging request (master) or response (slave) on the air.
  struct RangingRequest {
    uint64_t start_us = 0;
    uint64_t end_us = 0;                // end of the request at the master
    uint64_t response_deadline_us = 0;  // the master's answer must come by then
    uint32_t frequency_hz = 0;
    rf::LoraAirParams air;
    double power_dbm = 0;
    uint32_t address = 0;   // the master's request address (0x0912..0x0915)
    uint32_t exchange = 0;  // per-model sequence number
  };
  struct RangingResponse {
    uint64_t start_us = 0;
    uint64_t end_us = 0;  // at the slave
    uint32_t frequency_hz = 0;
    rf::LoraAirParams air;
    double power_dbm = 0;
    uint32_t address = 0;  // the request's address it answers
  };
  // What the owner tells the master about the exchange.
  struct RangingAnswer {
    double distance_m = 0;      // true distance
    double snr_master_db = 10;  // SNR of the response at the master
    double snr_slave_db = 10;   // SNR of the request at the slave
    double rssi_dbm = -80;      // for 0x0964
    double freq_error_hz = 0;   // for the FEI registers
  };
  enum class SlaveOutcome : uint8_t { not_listening, discarded, answered };

  Sx1280Model();
  explicit Sx1280Model(const Params &p);

  void transfer(uint64_t now_us, const uint8_t *tx, uint8_t *rx, size_t len) override;
  uint64_t next_event_us() const override;
  void advance_to(uint64_t now_us) override;

  // The node's NRESET output: low holds the chip in reset (BUSY high); the
  // chip boots on the rising edge (BUSY high for Timing::boot_us).
  void set_reset_line(uint64_t now_us, bool level);

  bool busy() const { return busy_; }
  bool dio1() const { return dio1_; }
  void set_busy_listener(std::function<void(uint64_t at_us, bool level)> f) { busy_listener_ = std::move(f); }
  void set_dio1_listener(std::function<void(uint64_t at_us, bool level)> f) { dio1_listener_ = std::move(f); }
  void set_tx_listener(std::function<void(const TxFrame &)> f) { tx_listener_ = std::move(f); }
  void set_ranging_request_listener(std::function<void(const RangingRequest &)> f) {
    request_listener_ = std::move(f);
  }
  void set_ranging_response_listener(std::function<void(const RangingResponse &)> f) {
    response_listener_ = std::move(f);
  }
  // Called with the time whenever the operating mode changes (power model).
  void set_mode_listener(std::function<void(uint64_t at_us)> f) { mode_listener_ = std::move(f); }

  struct RxState {
    bool listening = false;
    PacketType packet_type = PacketType::lora;
    bool ranging_slave = false;
    uint32_t frequency_hz = 0;
    int spreading_factor = 0;
    double bandwidth_hz = 0;
    bool operator==(const RxState &) const = default;
  };
  RxState rx_state() const;
  void set_rx_listener(std::function<void(uint64_t at_us, const RxState &)> f) {
    rx_listener_ = std::move(f);
  }

  // A LoRa packet whose reception ends now. False (counted in missed()) when
  // the chip is not in LoRa RX or the packet does not fit. Sets HeaderValid,
  // RxDone (+ CrcError unless crc_ok), the buffer at the RX base, the packet
  // status (rssiSync = -2 rssi, snr * 4) and the FEI registers.
  bool deliver(uint64_t now_us, const uint8_t *bytes, size_t len, double rssi_dbm, double snr_db,
               bool crc_ok = true, double freq_error_hz = 0.0);
  bool deliver(uint64_t now_us, const std::vector<uint8_t> &b, double rssi_dbm, double snr_db,
               bool crc_ok = true, double freq_error_hz = 0.0) {
    return deliver(now_us, b.data(), b.size(), rssi_dbm, snr_db, crc_ok, freq_error_hz);
  }
  // A packet's preamble was detected now: a single reception's timeout is
  // stopped (the packet then ends with deliver()).
  void notify_preamble(uint64_t now_us);

  // Ranging, slave side: a request ends at this chip now.
  SlaveOutcome ranging_request_arrived(uint64_t now_us, const RangingRequest &req, double snr_db,
                                       double rssi_dbm = -80);
  // The response end time of the last answered request.
  uint64_t last_response_end_us() const { return last_response_end_us_; }
  // Ranging, master side: the response ends at the master now. False when
  // no request is pending or the deadline has passed.
  bool ranging_answer(uint64_t now_us, const RangingAnswer &a);

  // The noise law (see RangingNoise), in metres.
  static double ranging_sigma_m(const RangingNoise &n, int sf, double bw_hz, double snr_master_db,
                                double snr_slave_db);
  // Metres per raw LSB: 150 / (2^12 * BW[MHz]).
  static double ranging_lsb_m(double bw_hz) { return 36621.09375 / bw_hz; }
  // SX1280 LoRa time on air: rf::sx1280_time_on_air_s (the Semtech form of
  // hardware-facts §2: SF5/SF6 with 6.25 preamble symbols and no +8 bits;
  // SF11/12 with 4(SF-2)), shared with the S-band RF channel.
  static double time_on_air_s(const rf::LoraAirParams &p, size_t payload_len);
  static uint64_t time_on_air_us(const rf::LoraAirParams &p, size_t payload_len);
  // The LoRa bandwidth code of SetModulationParams in Hz, 0 if not one.
  static double bandwidth_hz(uint8_t code);

  // --- inspection and fault injection --------------------------------------
  Mode mode() const { return mode_; }
  PacketType packet_type() const { return packet_type_; }
  bool sleeping() const { return mode_ == Mode::sleep; }
  bool in_reset() const { return in_reset_; }
  uint8_t status_byte() const;
  uint16_t irq_status() const { return irq_; }
  uint16_t irq_mask() const { return irq_mask_; }
  uint16_t dio1_mask() const { return dio_mask_[0]; }
  uint8_t reg(uint16_t addr) const { return addr < kRegSize ? regs_[addr] : 0; }
  void poke_reg(uint16_t addr, uint8_t v) {
    if (addr < kRegSize) regs_[addr] = v;
  }
  const uint8_t *buffer() const { return buf_; }
  uint32_t frequency_hz() const;
  rf::LoraAirParams air_params() const;
  bool iq_inverted() const { return (pkt_[4] & 0x40) == 0; }
  double tx_power_dbm() const { return -18.0 + tx_power_; }
  uint8_t tx_ramp() const { return tx_ramp_; }
  uint8_t regulator_mode() const { return regulator_; }
  bool ranging_master() const { return ranging_role_ == 0x01; }
  bool advanced_ranging() const { return advanced_ranging_ != 0; }
  uint32_t slave_address() const;
  uint32_t request_address() const;
  int address_width_bits() const { return 8 * (1 + (regs_[0x0931] >> 6)); }
  uint16_t ranging_calibration() const { return static_cast<uint16_t>((regs_[0x092C] << 8) | regs_[0x092D]); }
  uint8_t modulation_param(int i) const { return mod_[i]; }
  uint8_t packet_param(int i) const { return pkt_[i]; }
  uint8_t tx_base() const { return tx_base_; }
  uint8_t rx_base() const { return rx_base_; }
  // The last ranging result as a signed 24-bit raw value, and the distance
  // the model measured (before quantisation) for tests.
  int32_t last_raw_result() const { return last_raw_; }
  double last_measured_m() const { return last_measured_m_; }
  void set_rssi_inst(double dbm) { rssi_inst_dbm_ = dbm; }

  const std::vector<TxFrame> &transmissions() const { return tx_log_; }
  uint32_t missed() const { return missed_; }
  uint64_t spi_transactions() const { return spi_transactions_; }
  uint32_t busy_violations() const { return busy_violations_; }
  uint32_t ignored_accesses() const { return ignored_accesses_; }  // in reset / booting
  uint32_t wakeups() const { return wakeups_; }
  uint32_t bad_commands() const { return bad_commands_; }        // status 4: opcode / params
  uint32_t failed_commands() const { return failed_commands_; }  // status 5: cannot execute
  uint32_t resets() const { return resets_; }
  uint32_t ranging_requests() const { return requests_; }
  uint32_t ranging_results() const { return results_; }
  uint32_t ranging_timeouts() const { return ranging_timeouts_; }
  uint32_t slave_responses() const { return slave_responses_; }
  uint32_t slave_discards() const { return slave_discards_; }
  // Result register reads without 0x097F bit 1 set, or with a result type
  // other than raw (the driver must never do either).
  uint32_t unfrozen_result_reads() const { return unfrozen_reads_; }
  uint32_t nonraw_result_reads() const { return nonraw_reads_; }
  // TX or RX started with register 0x0925 not matching the SF (§1.4).
  uint32_t sf_register_mismatches() const { return sf_mismatches_; }

  // BUSY never falls again (a wedged chip) until reset.
  void set_busy_stuck(bool stuck);
  // TX never completes (no TxDone): a dead PA or modem.
  void set_tx_stuck(bool stuck) { tx_stuck_ = stuck; }

  static constexpr uint16_t kRegSize = 0x1000;

 private:
  void power_on_reset();
  void reset_config();
  void execute(uint64_t now_us, const uint8_t *tx, uint8_t *rx, size_t len);
  void set_busy_for(uint64_t now_us, uint32_t us);
  void update_busy(uint64_t at_us);
  void raise(uint64_t at_us, uint16_t irq);
  void update_dio1(uint64_t at_us);
  void set_mode(uint64_t at_us, Mode m);
  void notify(uint64_t at_us);
  void cancel_activity();
  void start_tx(uint64_t now_us, uint32_t timeout_us);
  void start_rx(uint64_t now_us, uint16_t count, uint32_t timeout_us);
  uint8_t read_reg(uint16_t addr);
  void write_reg(uint64_t now_us, uint16_t addr, uint8_t v);
  uint32_t timeout_us(uint8_t base, uint16_t count) const;
  uint64_t leg_us() const;
  bool sf_register_ok() const;
  void set_fei(double freq_error_hz);
  double gaussian();

  Params p_;
  std::mt19937_64 rng_;
  uint8_t regs_[kRegSize] = {};
  uint8_t buf_[256] = {};
  Mode mode_ = Mode::stdby_rc;
  PacketType packet_type_ = PacketType::gfsk;
  uint8_t cmd_status_ = 0;
  uint8_t mod_[3] = {};
  uint8_t pkt_[7] = {};
  uint8_t rf_[3] = {};
  uint8_t tx_power_ = 0x1F;
  uint8_t tx_ramp_ = 0xE0;
  uint8_t tx_base_ = 0, rx_base_ = 0;
  uint8_t regulator_ = 0;
  uint8_t ranging_role_ = 0;
  uint8_t advanced_ranging_ = 0;
  uint8_t sleep_config_ = 0;
  uint8_t cad_symbols_ = 0;
  uint16_t irq_ = 0;
  uint16_t irq_mask_ = 0;
  uint16_t dio_mask_[3] = {};
  uint8_t rx_len_ = 0;
  uint8_t pkt_status_[5] = {};
  double rssi_inst_dbm_ = -105.0;

  bool in_reset_ = false;
  bool busy_stuck_ = false;
  bool busy_ = false;
  bool dio1_ = false;
  bool tx_stuck_ = false;
  bool rx_continuous_ = false;
  uint64_t busy_until_ = 0;
  // Pending events (kNoEvent when none).
  uint64_t tx_end_us_ = kNoEvent;
  uint64_t rx_timeout_at_ = kNoEvent;
  uint64_t cad_end_us_ = kNoEvent;
  uint64_t master_deadline_us_ = kNoEvent;
  uint64_t slave_resp_end_us_ = kNoEvent;
  uint64_t last_response_end_us_ = 0;
  bool master_pending_ = false;

  int32_t last_raw_ = 0;
  double last_measured_m_ = 0;
  uint32_t exchange_seq_ = 0;

  uint32_t missed_ = 0, busy_violations_ = 0, ignored_accesses_ = 0, wakeups_ = 0;
  uint32_t bad_commands_ = 0, failed_commands_ = 0, resets_ = 0;
  uint32_t requests_ = 0, results_ = 0, ranging_timeouts_ = 0, slave_responses_ = 0, slave_discards_ = 0;
  uint32_t unfrozen_reads_ = 0, nonraw_reads_ = 0, sf_mismatches_ = 0;
  uint64_t spi_transactions_ = 0;
  std::vector<TxFrame> tx_log_;

  std::function<void(uint64_t, bool)> busy_listener_;
  std::function<void(uint64_t, bool)> dio1_listener_;
  std::function<void(const TxFrame &)> tx_listener_;
  std::function<void(const RangingRequest &)> request_listener_;
  std::function<void(const RangingResponse &)> response_listener_;
  std::function<void(uint64_t)> mode_listener_;
  std::function<void(uint64_t, const RxState &)> rx_listener_;
  RxState last_rx_{};
  uint8_t last_mode_key_ = 0xFF;
};

}  // namespace swarmsat::sim
