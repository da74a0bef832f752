// The simulator bus: message types and constants. Layouts are in
// docs/wire-protocol.md; this header and that page change together.
#pragma once
#include <cstdint>

namespace hal::wire {

inline constexpr uint16_t kVersion = 1;

enum class Type : uint8_t {
  // node -> simulator; "posted" ones get no reply
  hello = 0x01,
  spi_xfer = 0x10,
  spi_poll = 0x11,
  i2c_xfer = 0x12,
  spi_xfer_when = 0x13,  // spi_xfer once a pin is at a level (a radio's BUSY low)
  spi_batch_when = 0x14,  // a sequence of spi_xfer_when, one reply
  uart_config = 0x20,  // posted
  uart_write = 0x21,   // posted
  gpio_config = 0x30,  // posted
  gpio_write = 0x31,   // posted
  gpio_read = 0x32,
  gpio_wait_level = 0x33,
  adc_read = 0x40,
  store_info = 0x48,
  store_read = 0x49,
  store_program = 0x4A,
  store_erase = 0x4B,
  wdt_start = 0x50,  // posted
  wdt_kick = 0x51,   // posted
  wait = 0x52,
  time_get = 0x53,
  reset_request = 0x54,  // posted; the node stops, the simulator restarts it
  bye = 0x55,            // posted; the node is exiting with a code
  advance = 0x56,        // posted; the node's clock moved to u64 now within its horizon

  // simulator -> node; every payload starts with u64 now_us
  hello_ack = 0x81,
  spi_data = 0x90,
  spi_batch_data = 0x94,
  i2c_data = 0x92,
  gpio_level = 0xB2,
  gpio_waited = 0xB3,
  adc_value = 0xC0,
  store_geometry = 0xC8,
  store_data = 0xC9,
  store_done = 0xCA,
  wake = 0xD2,
  time = 0xD3,
  error = 0xFF,
};

enum class NodeKind : uint8_t { host = 0, qemu = 1 };

// Records that follow the fixed part of a WAKE.
enum class WakeRecord : uint8_t { uart_rx = 0x01 };

// Error codes carried by an ERROR frame.
enum class ErrorCode : uint8_t {
  version_mismatch = 1,
  bad_frame = 2,
  unexpected_type = 3,
  runaway = 4,  // requests without ever waiting: the simulator's watchdog
};

}  // namespace hal::wire
