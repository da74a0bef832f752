// Error values shared by every HAL interface and the firmware above it.
// Errors are values: hardware faults and bad input are reported, never asserted.
#pragma once
#include <cstdint>

namespace hal {

enum class Status : uint8_t {
  ok = 0,
  timeout,           // a bounded wait ran out before its condition held
  nack,              // I2C address or data byte not acknowledged
  bus_error,         // electrical/protocol fault on a bus (arbitration loss, stuck line)
  busy,              // the device or bus is in use; try again later
  invalid_argument,  // caller broke the interface contract (range, alignment, length)
  no_device,         // nothing answers at this address / chip select
  io_error,          // transport to the device failed (link lost, frame rejected)
  crc_error,         // data arrived but failed its integrity check
  overflow,          // a buffer was too small; data was dropped and counted
  not_supported,     // this backend cannot do it
  not_erased,        // storage: program over bits that are not erased
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::timeout: return "timeout";
    case Status::nack: return "nack";
    case Status::bus_error: return "bus_error";
    case Status::busy: return "busy";
    case Status::invalid_argument: return "invalid_argument";
    case Status::no_device: return "no_device";
    case Status::io_error: return "io_error";
    case Status::crc_error: return "crc_error";
    case Status::overflow: return "overflow";
    case Status::not_supported: return "not_supported";
    case Status::not_erased: return "not_erased";
  }
  return "unknown";
}

// Wake-up sources are bits. A board assigns each GPIO edge source and UART
// receiver one bit when it is composed; the scheduler only sees masks.
using EventMask = uint32_t;
// The platform asks the software to stop (simulation end, power removal).
inline constexpr EventMask kEventShutdown = 1u << 31;

}  // namespace hal
