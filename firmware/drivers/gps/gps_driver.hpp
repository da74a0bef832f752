// SkyTraq S1216 GPS receiver on a UART (hardware-facts §4), with its EN_GPS
// power switch when the board gives one.
//
// Nothing here blocks (DESIGN.md §3). A task calls poll(now) when woken by
// rx_event() (or periodically): it drains at most max_bytes_per_poll bytes
// from the UART through the parser (gps_parser.hpp) and returns the number
// of records committed. Configuration commands are sent with
// send_command() and its helpers; the reply (ACK 0x83 / NACK 0x84 naming the
// command) is waited for without waiting: command_state() is pending until
// a reply is parsed or poll() runs at or after command_deadline_us(), when
// it becomes timed_out. A task that sends a command therefore also waits
// for rx_event() with a timeout of at most the ACK bound. One command is in
// flight at a time; another is refused with busy.
//
// Power: power_on() drives EN_GPS high and starts the warm-up (the receiver
// is not listening yet: commands are refused with busy until it ends);
// power_off() drives it low, ends what is in flight (a frame being received
// is counted as truncated, a pending command as timed out) and from then on
// bytes read are discarded and counted. Without a pin the receiver is taken
// as always powered (the App switches EN_GPS itself) and power_on/off return
// not_supported.
#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/result.hpp"
#include "firmware/drivers/gps/gps_parser.hpp"
#include "firmware/drivers/gps/skytraq.hpp"
#include "hal/gpio.hpp"
#include "hal/uart.hpp"

namespace swarmsat::drivers {

struct GpsDriverConfig {
  uint32_t ack_timeout_us = 1000000;  // replies come within a few hundred ms at 9600 baud
  uint32_t warmup_us = 2000000;       // after EN_GPS goes high (the PyCubed examples wait 2 s)
  uint32_t max_bytes_per_poll = 512;  // ~0.5 s of 9600 baud; the rest waits for the next poll
};

enum class GpsCommandState : uint8_t { idle, pending, acked, nacked, timed_out };
const char* to_string(GpsCommandState s);

struct GpsDriverCounters {
  uint32_t commands_sent = 0;
  uint32_t acks = 0;  // replies to the command in flight
  uint32_t nacks = 0;
  uint32_t ack_timeouts = 0;
  uint32_t stray_replies = 0;  // an ACK/NACK for no command, or another one
  uint32_t write_errors = 0;   // the UART refused the command
  uint32_t busy_refusals = 0;  // a command while one was in flight, off or warming up
  uint32_t bad_commands = 0;   // an argument the receiver does not accept
  uint32_t power_ons = 0;
  uint32_t power_offs = 0;
  uint32_t poll_limit_hits = 0;  // a poll stopped at max_bytes_per_poll
  uint64_t bytes_while_off = 0;  // read and discarded with the receiver off
};

class GpsDriver final : private GpsListener {
 public:
  // `listener` (optional) is told of every committed record and reply.
  explicit GpsDriver(hal::Uart& uart, hal::GpioPin* power = nullptr, const GpsDriverConfig& cfg = {},
                     GpsListener* listener = nullptr)
      : uart_(uart), power_(power), cfg_(cfg), listener_(listener), parser_(this) {}

  Status power_on(uint64_t now_us);
  Status power_off();
  bool powered() const { return power_ == nullptr || on_; }
  bool warming_up(uint64_t now_us) const { return power_ != nullptr && on_ && now_us < ready_at_us_; }

  // Drains the UART (bounded) through the parser and checks the reply
  // deadline. Returns the records committed in this call.
  uint32_t poll(uint64_t now_us);

  // Frames and sends `payload` (message ID first); the reply is expected by
  // now_us + ack_timeout_us. busy while a command is in flight, the receiver
  // is off or warming up; the UART's error if the write fails.
  Status send_command(const uint8_t* payload, size_t len, uint64_t now_us);
  Status set_message_type(skytraq::MessageType type, skytraq::Attribute attr, uint64_t now_us);
  Status set_update_rate(uint8_t hz, skytraq::Attribute attr, uint64_t now_us);
  Status set_power_mode(skytraq::PowerMode mode, skytraq::Attribute attr, uint64_t now_us);
  Status set_nmea_intervals(const skytraq::NmeaIntervals& iv, skytraq::Attribute attr, uint64_t now_us);

  GpsCommandState command_state() const { return cmd_state_; }
  uint8_t command_id() const { return cmd_id_; }
  uint64_t command_deadline_us() const { return cmd_deadline_us_; }

  hal::EventMask rx_event() const { return uart_.rx_event(); }
  const GpsFix& last_fix() const { return parser_.last_fix(); }
  uint32_t fix_count() const { return parser_.fix_count(); }
  const GpsParser& parser() const { return parser_; }
  const GpsCounters& parser_counters() const { return parser_.counters(); }
  const GpsDriverCounters& counters() const { return counters_; }
  // End of a stream (a replay's end of file): see GpsParser::finish().
  void finish() { parser_.finish(); }

 private:
  void on_fix(const GpsFix& fix) override;
  void on_reply(uint8_t msg_id, bool ack) override;
  Status send_built(size_t len, uint64_t now_us);

  hal::Uart& uart_;
  hal::GpioPin* power_;
  GpsDriverConfig cfg_;
  GpsListener* listener_;
  GpsParser parser_;
  GpsDriverCounters counters_{};
  bool on_ = false;
  uint64_t ready_at_us_ = 0;
  uint32_t new_fixes_ = 0;
  GpsCommandState cmd_state_ = GpsCommandState::idle;
  uint8_t cmd_id_ = 0;
  uint64_t cmd_deadline_us_ = 0;
  uint8_t cmd_[skytraq::kMaxCommand] = {};
  uint8_t tx_[skytraq::kMaxCommand + skytraq::kOverhead] = {};
};

}  // namespace swarmsat::drivers
