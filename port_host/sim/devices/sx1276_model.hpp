// Semtech SX1276 at the register/FIFO level (LoRa mode), so the real
// firmware driver runs against it (issue 4).
//
// SPI: the first byte is the address with bit 7 = write; the following bytes
// auto-increment the address, except at RegFifo (0x00), where each byte
// reads or writes the FIFO at RegFifoAddrPtr and advances it (8-bit wrap).
//
// Modelled: RegVersion 0x12, the OpMode state machine (sleep / standby / TX /
// RX continuous / RX single; LongRangeMode changes only in sleep; FSK mode
// is register storage only), the 256-byte FIFO (cleared in sleep), the IRQ
// flags with RegIrqFlagsMask and write-1-to-clear, RegDioMapping1's DIO0
// (RxDone / TxDone / CadDone), the RESET line.
// Timing is simulated time: TX computes its time on air with the
// simulator's own Semtech formula (sim/rf/lora_airtime) and sets TxDone and
// DIO0 at now + ToA; RX single sets RxTimeout after SymbTimeout symbols.
// The owner advances the model (advance_to) to next_event_us() and hears
// DIO0 through the listener; received packets arrive via deliver(), which
// the RF channel will call at the end of a packet's airtime.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "port_host/sim/devices/device_model.hpp"
#include "port_host/sim/rf/lora_airtime.hpp"

namespace swarmsat::sim {

class Sx1276Model final : public SpiModel, public TimedModel {
 public:
  enum class Mode : uint8_t { sleep, standby, fstx, tx, fsrx, rx_continuous, rx_single, cad };

  // A transmission as the RF channel needs it.
  struct TxFrame {
    uint64_t start_us = 0;
    uint64_t end_us = 0;
    uint32_t frequency_hz = 0;
    rf::LoraAirParams air;
    uint8_t sync_word = 0x12;
    double power_dbm = 0;  // at the chip's pin, from RegPaConfig/RegPaDac
    std::vector<uint8_t> payload;
  };

  Sx1276Model() { power_on_reset(); }

  void transfer(uint64_t now_us, const uint8_t* tx, uint8_t* rx, size_t len) override;

  // Time of the next internal event (TxDone, RxTimeout), kNoEvent if none.
  uint64_t next_event_us() const override;
  // Processes every event due at or before now_us, in time order.
  void advance_to(uint64_t now_us) override;

  bool dio0() const { return dio0_; }
  // Called with the event time whenever DIO0 changes.
  void set_dio0_listener(std::function<void(uint64_t at_us, bool level)> f) { dio0_listener_ = std::move(f); }
  // Called when a transmission starts (the frame carries its end time).
  void set_tx_listener(std::function<void(const TxFrame&)> f) { tx_listener_ = std::move(f); }

  // What the receiver listens for: the RF channel needs to know exactly when
  // the chip is in LoRa RX, on which carrier and modulation.
  struct RxState {
    bool listening = false;
    uint32_t frequency_hz = 0;
    int spreading_factor = 0;
    double bandwidth_hz = 0;
    bool operator==(const RxState&) const = default;
  };
  RxState rx_state() const;
  // Called with the time whenever the operating mode or the reset state
  // changes (for the power model: sleep, standby, RX and TX draw differently).
  void set_mode_listener(std::function<void(uint64_t at_us)> f) { mode_listener_ = std::move(f); }
  // Called with the time whenever rx_state() changes.
  void set_rx_listener(std::function<void(uint64_t at_us, const RxState&)> f) { rx_listener_ = std::move(f); }

  // The node's NRESET output: low holds the chip in reset (registers to
  // their reset values, DIO0 low); the chip boots on the rising edge.
  void set_reset_line(uint64_t now_us, bool level);

  // A packet whose reception ends now. Returns false (and counts it in
  // missed()) when the chip is not in LoRa RX or the packet is too long.
  // Sets RxDone (+ PayloadCrcError unless crc_ok), ValidHeader,
  // RegRxNbBytes, RegFifoRxCurrentAddr, RegPktSnrValue, RegPktRssiValue and
  // RegFei* consistent with the driver's formulas (datasheet §4.1.5, §5.5.5).
  bool deliver(uint64_t now_us, const uint8_t* bytes, size_t len, double rssi_dbm, double snr_db,
               bool crc_ok, double freq_error_hz = 0.0);
  bool deliver(uint64_t now_us, const std::vector<uint8_t>& bytes, double rssi_dbm, double snr_db,
               bool crc_ok, double freq_error_hz = 0.0) {
    return deliver(now_us, bytes.data(), bytes.size(), rssi_dbm, snr_db, crc_ok, freq_error_hz);
  }

  // --- inspection and fault injection --------------------------------------
  uint8_t reg(uint8_t addr) const { return regs_[addr & 0x7F]; }
  const uint8_t* fifo() const { return fifo_; }
  Mode mode() const { return static_cast<Mode>(regs_[0x01] & 0x07); }
  bool lora() const { return (regs_[0x01] & 0x80) != 0; }
  bool in_reset() const { return in_reset_; }
  uint32_t frequency_hz() const;
  rf::LoraAirParams air_params() const;
  double tx_power_dbm() const;  // chip output programmed in RegPaConfig/RegPaDac
  const std::vector<TxFrame>& transmissions() const { return tx_log_; }
  uint32_t missed() const { return missed_; }
  uint64_t spi_transactions() const { return spi_transactions_; }
  uint32_t resets() const { return resets_; }
  // SPI accesses while in reset or within 5 ms of its release (ignored: MISO reads 0).
  uint32_t ignored_accesses() const { return ignored_accesses_; }
  void set_version(uint8_t v) { version_ = v; regs_[0x42] = v; }  // a different chip
  // TX never completes (no TxDone, DIO0 stays low): a dead PA or modem.
  void set_tx_stuck(bool stuck) { tx_stuck_ = stuck; }

 private:
  void power_on_reset();
  uint8_t read_reg(uint8_t addr);
  void write_reg(uint64_t now_us, uint8_t addr, uint8_t value);
  void set_mode(uint64_t now_us, uint8_t new_op);
  void raise(uint64_t at_us, uint8_t irq);
  void update_dio0(uint64_t at_us);
  void notify_rx(uint64_t at_us);

  uint8_t regs_[128] = {};
  uint8_t fifo_[256] = {};
  uint8_t version_ = 0x12;
  uint8_t rx_write_ptr_ = 0;
  bool dio0_ = false;
  bool in_reset_ = false;
  bool tx_stuck_ = false;
  uint64_t tx_end_us_ = kNoEvent;
  uint64_t rx_timeout_us_ = kNoEvent;
  uint32_t missed_ = 0;
  uint32_t resets_ = 0;
  uint32_t ignored_accesses_ = 0;
  uint64_t boot_ready_us_ = 0;
  uint64_t spi_transactions_ = 0;
  std::vector<TxFrame> tx_log_;
  std::function<void(uint64_t, bool)> dio0_listener_;
  std::function<void(const TxFrame&)> tx_listener_;
  std::function<void(uint64_t, const RxState&)> rx_listener_;
  RxState last_rx_{};
  std::function<void(uint64_t)> mode_listener_;
  uint8_t last_mode_key_ = 0xFF;
};

}  // namespace swarmsat::sim
