// The flight log as the App uses it: the SPI NOR driver and the log store
// on the board's log flash, mounted at boot in the mode the reset calls for,
// and the typed records the tasks hand it (dosimeter readings, power
// samples, events). docs/formats/log-records.md has the records.
#pragma once
#include <cstdint>

#include "firmware/app/modes.hpp"
#include "firmware/app/telemetry.hpp"
#include "firmware/drivers/spi_nor/spi_nor.hpp"
#include "firmware/log/log_store.hpp"
#include "firmware/tasks/dosimeter_task.hpp"
#include "firmware/tasks/nav_sink.hpp"
#include "hal/reset_info.hpp"
#include "hal/spi.hpp"

namespace swarmsat::app {

struct FlightLogCounters {
  uint32_t records = 0;   // committed by this boot
  uint32_t failures = 0;  // appends that did not commit (the store counts why)
};

class FlightLog final : public tasks::DosimeterSink, public tasks::NavSink {
 public:
  explicit FlightLog(hal::SpiDevice& flash) : nor_(flash), store_(nor_) {}

  // Identifies the flash and mounts the log. After a power loss (power_on,
  // brown_out, unknown) appends continue in a fresh sector, since a torn
  // program can leave cells that read erased but are not; after a reset with
  // the flash powered, in the last sector if it is clean.
  Status start(hal::ResetCause cause);
  bool ready() const { return ready_; }

  void on_dosimeter_reading(const tasks::DosimeterReading& r) override;
  void on_nav_state(const flight_log::NavStateRecord& r, uint64_t now_us) override;
  void log_power(uint64_t now_us, const Telemetry& tlm, Mode mode, bool charging);
  void log_event(uint64_t now_us, uint16_t code, uint32_t arg0, uint32_t arg1, const char* text);

  const flight_log::LogStore& store() const { return store_; }
  flight_log::LogStore& store() { return store_; }
  const FlightLogCounters& counters() const { return counters_; }

 private:
  void append(flight_log::RecordType type, uint64_t now_us, const uint8_t* payload, size_t len);

  drivers::SpiNor nor_;
  flight_log::LogStore store_;
  bool ready_ = false;
  FlightLogCounters counters_;
};

}  // namespace swarmsat::app
