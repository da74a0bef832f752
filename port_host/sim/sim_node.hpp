// Internal to the simulator: the per-node state that its three source files
// (simulator.cpp: the clock; simulator_launch.cpp: starting and stopping
// nodes; simulator_wire.cpp: the conversation) share. Not a public header.
#pragma once
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hal/wire/codec.hpp"
#include "port_host/sim/devices/device_model.hpp"
#include "port_host/sim/devices/gps_receiver_model.hpp"
#include "port_host/sim/devices/dosimeter_model.hpp"
#include "port_host/sim/devices/spi_nor_model.hpp"
#include "port_host/sim/devices/sx1276_model.hpp"
#include "port_host/sim/devices/sx1280_model.hpp"
#include "port_host/sim/power/power_model.hpp"
#include "port_host/sim/simulator.hpp"

namespace swarmsat::sim::detail {

inline constexpr uint64_t kNever = ~uint64_t{0};

inline double wall_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

inline void put_u16(std::vector<uint8_t>& v, uint16_t x) {
  v.push_back(uint8_t(x));
  v.push_back(uint8_t(x >> 8));
}
inline void put_u32(std::vector<uint8_t>& v, uint32_t x) {
  for (int i = 0; i < 4; ++i) v.push_back(uint8_t(x >> (8 * i)));
}
inline void put_u64(std::vector<uint8_t>& v, uint64_t x) {
  for (int i = 0; i < 8; ++i) v.push_back(uint8_t(x >> (8 * i)));
}

}  // namespace swarmsat::sim::detail

namespace swarmsat::sim {

// The names the simulator's source files share (this header is theirs alone).
using hal::Status;
using hal::wire::FrameView;
using hal::wire::Reader;
using hal::wire::Type;
using detail::kNever;
using detail::put_u16;
using detail::put_u32;
using detail::put_u64;
using detail::wall_now;

// An operation the simulator answers later in simulated time: a storage
// program that takes milliseconds, a pin handshake, a register poll.
struct Simulator::Blocked {
  uint64_t next_check = detail::kNever;
  // Called at next_check (and after device events); true once it replied.
  std::function<bool(uint64_t now)> check;
};

// A spi_batch_when in progress (Simulator::run_batch).
struct Simulator::SpiBatch {
  SpiModel* m = nullptr;
  uint16_t pin = 0;
  bool level = false;
  uint32_t timeout_us = 0;
  std::vector<std::vector<uint8_t>> tx;
  size_t done = 0;
  std::vector<uint8_t> reply;  // status, u16 done, the received bytes so far
  bool waiting = false;        // inside wait_level's first call
};

struct Simulator::Node {
  size_t index = 0;
  NodeSpec spec;
  uint32_t seed = 0;
  // link
  int rfd = -1, wfd = -1;
  pid_t pid = -1;
  std::thread thread;
  int thread_rc = -1;
  std::string fifo_prefix;
  hal::wire::FrameDecoder decoder;
  // lockstep state
  enum class State { running, waiting, blocked, off, finished } state = State::finished;
  uint64_t power_on_at = detail::kNever;  // while off: when power comes back
  uint64_t wait_until = 0;
  uint32_t wait_mask = 0;
  uint32_t pending = 0;
  Blocked blocked;
  // The rest of a request that went on after a blocked wait (spi_batch_when):
  // run by serve() before the next frame is read, where the node's next
  // request would have been handled had it been a request of its own.
  std::function<void()> resume;
  uint64_t requests_since_wait = 0;
  bool shutting_down = false;
  int bye_code = -1;
  // The node's own clock: at or ahead of the simulator's lockstep time, never
  // beyond the horizon it was granted in its last WAKE.
  uint64_t local_us = 0;
  uint64_t horizon_us = 0;
  hal::ResetCause reset_cause = hal::ResetCause::power_on;
  // devices
  ConsoleUart console;
  GpioBank gpio;
  std::unique_ptr<StorageDevice> nvm;
  DeviceRegistry devices;  // SPI and I2C models, by bus and chip select / address
  Sx1276Model* uhf = nullptr;  // owned by `devices` when the scenario gives one
  Sx1280Model* sband = nullptr;  // the S-band radio (scenario device "sx1280"), likewise
  SpiNorModel* log_flash = nullptr;  // the flight log's flash, likewise
  std::map<uint8_t, uint32_t> adc_mv;
  std::map<uint8_t, std::vector<uint8_t>> uart_rx;  // bytes waiting for the next WAKE
  std::map<uint8_t, uint32_t> uart_event;           // the event bit each UART raises (uart_config)
  std::unique_ptr<GpsReceiverModel> gps;            // scenario device "gps"
  uint64_t gps_fixes_delivered = 0;
  // The receiver's own error at each recent fix (GPS ms -> metres), for
  // telling whether a NAV estimate beats the fix it was updated with.
  std::map<int64_t, double> gps_fix_err_m;
  struct NavSample {
    double t_s, pos_err_m, vel_err_mps, sigma_m;
  };
  std::vector<NavSample> nav_samples;  // one per NAV line, for the summary plot
  double nav_first_t_s = 0;            // of the first NAV line
  // With "rtn_target": each NAV line's position error in the target's truth
  // RTN frame (port_host/sim/rtn_report.cpp), and the chaser phase's start
  // (its CHASER line; -1: none).
  struct RtnSample {
    double t_s, r, t, n;
  };
  std::vector<RtnSample> rtn_samples;
  double chaser_start_t_s = -1;
  struct RangeSample {
    double t_s;
    size_t peer;
    double truth_m, raw_err_m, cal_err_m;
  };
  std::vector<RangeSample> range_samples;  // one per RANGE line, for the summary plot
  struct AttemptSample {
    double dist_m;
    bool ok;
  };
  std::vector<AttemptSample> range_attempts;  // every exchange this node ran as master
  struct BulkSample {
    double t_s, dist_m, goodput_bps;
    bool ok;
  };
  std::vector<BulkSample> bulk_samples;  // one per BULKTX line
  struct TeamSample {
    double t_s;
    size_t peer;
    double err_m;
  };
  std::vector<TeamSample> team_samples;  // one per TEAM line: this node's prediction of `peer`
  double team_tol_m = 0;
  double first_share_s = -1, last_share_s = -1;
  double range_first_t_s = 0;
  // the power model (scenario "power"): battery, solar input, loads
  std::unique_ptr<power::PowerModel> power;
  bool browned_out = false;  // the battery collapsed: the node is off until it recovers
  struct PowerSample {
    double t_s, battery_v, soc, solar_ma;
    int mode;
  };
  std::vector<PowerSample> power_samples;  // one a minute, for the summary plot
  uint64_t next_power_sample_us = 0;
  int mode_index = -1;  // the node's mode from its MODE lines (-1: booting)
  // the node's watchdog
  bool wdt_started = false;
  uint64_t wdt_timeout_us = 0, wdt_last_kick = 0;
  NodeSummary sum;

  explicit Node(std::function<void(const std::string&)> on_line) : console(std::move(on_line)) {}
};

}  // namespace swarmsat::sim
