// The clock master (DESIGN.md §5): lockstep virtual time for every node.
// Code between two waits takes no simulated time; the clock advances only when
// every node waits, to the earliest deadline or device event. Nodes are served
// one at a time in scenario order, so a run with the same seed and builds gives
// the same event log whether host nodes are processes or threads.
#pragma once
#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hal/reset_info.hpp"
#include "hal/status.hpp"
#include "hal/wire/codec.hpp"
#include "port_host/sim/devices/console_uart.hpp"
#include "port_host/sim/devices/gpio_bank.hpp"
#include "port_host/sim/devices/storage_device.hpp"
#include "port_host/sim/event_log.hpp"
#include "port_host/sim/plot/line_plot.hpp"
#include "port_host/sim/rf_world.hpp"
#include "port_host/sim/scenario.hpp"

namespace swarmsat::sim {

// Runs one host node on a connected socket and returns its exit code. The
// simulator binary passes the node library's entry; tests may pass their own.
using NodeThreadEntry = int (*)(int fd);

struct SimOptions {
  std::string out_dir = "out/sim";
  std::string launch;                   // overrides the scenario when set
  std::string node_exe;                 // swarmsat-node for process launch
  std::string qemu_elf;                 // default image for kind qemu
  std::string qemu_bin = "qemu-system-arm";
  NodeThreadEntry thread_entry = nullptr;
  bool progress = true;
  uint64_t runaway_limit = 1000000;     // requests without a WAIT
  int unresponsive_s = 120;             // wall seconds a node may take to answer
  int max_restarts = 5;
  uint64_t quantum_us = 10000000;       // how far a node may run ahead of the clock
  double max_speed = 0;                 // > 0: at most this many times real time
};

// Mean, RMS and maximum of a series, accumulated one value at a time.
struct RunningStats {
  uint64_t n = 0;
  double sum = 0, sum_sq = 0, max = 0, min = 0;
  void add(double v) {
    if (n == 0 || v < min) min = v;
    ++n;
    sum += v;
    sum_sq += v * v;
    if (v > max) max = v;
  }
  double mean() const { return n ? sum / static_cast<double>(n) : 0; }
  double rms() const;
};

struct TaskSummary {
  uint64_t runs = 0, overruns = 0, worst_us = 0;
};

struct NodeSummary {
  std::string name, kind;
  uint32_t boots = 0, heartbeats = 0, mode_changes = 0, console_lines = 0;
  uint32_t watchdog_resets = 0, runaways = 0, restarts = 0;
  uint32_t radio_tx = 0;  // packets the node's radios transmitted
  uint32_t radio_rx = 0;  // packets put into its radio by the RF channel
  uint32_t radio_rx_crc_errors = 0;
  uint32_t radio_missed = 0;  // reached the chip while it could not take it
  uint32_t radio_not_listening = 0;  // in reach while the radio was not listening (channel)
  // The S-band radio (scenario device "sx1280"): packets sent, put into the
  // chip (of them with CRC errors), ranging requests sent as master and
  // results the master got (a request nobody answered times out).
  bool has_sband = false;
  uint32_t sband_tx = 0, sband_rx = 0, sband_rx_crc_errors = 0, sband_missed = 0;
  uint32_t sband_not_listening = 0;
  uint32_t ranging_requests = 0, ranging_answered = 0;
  // I2C buses (the bus models): transactions that found SDA held low, and
  // the backend's recovery attempts and successes.
  uint64_t i2c_stuck = 0, i2c_recovery_attempts = 0, i2c_recoveries = 0;
  // The GPS receiver model (scenario device "gps"): epochs output, of them with a fix.
  bool has_gps = false;
  uint64_t gps_epochs = 0, gps_fixes = 0, gps_commands = 0;
  RunningStats gps_pos_err_m, gps_vel_err_mps;  // the raw fixes against the truth
  // The on-board estimate (NAV lines) against the truth: all of them, and
  // those after the warm-up (half an orbit after the first).
  uint64_t nav_reports = 0;
  RunningStats nav_pos_err_m, nav_vel_err_mps, nav_conv_pos_err_m, nav_conv_vel_err_mps;
  uint64_t nav_beats_fix = 0, nav_compared = 0;  // converged estimates closer than their last fix
  double nav_warmup_s = 0;
  // With "rtn_target" (rtn_report.cpp): the NAV position error in the
  // target's truth RTN frame after convergence (from the chaser's start plus
  // one orbit), per axis (signed: RMS) and 3-D; how long after the start the
  // 3-D error stayed below 10 m for good (-1: it did not).
  bool has_rtn = false;
  RunningStats nav_rtn_r_m, nav_rtn_t_m, nav_rtn_n_m, nav_rtn_3d_m;
  double nav_rtn_conv_from_s = 0, nav_rtn_below_10m_after_s = -1;
  // S-band ranging (RANGE lines) against the truth distance: absolute
  // errors, uncalibrated and calibrated, and calibrated after an hour.
  uint64_t ranges = 0;
  RunningStats range_raw_err_m, range_cal_err_m, range_cal_conv_err_m;
  // The swarm (swarm_report.cpp): exchanges that failed (RANGE fail=), the
  // bulk link test as the sender saw it (BULKTX) and the receiver (BULK),
  // each teammate's prediction of others (TEAM) against their truth, and
  // this satellite's state broadcasts (SHARE).
  uint64_t range_failures = 0;
  uint64_t bulk_sessions = 0, bulk_complete = 0, bulk_received = 0, bulk_data_errors = 0;
  RunningStats bulk_goodput_bps, bulk_goodput_10km_bps, bulk_raw_fraction;  // complete sessions
  uint64_t team_predictions = 0, team_within_tol = 0, team_within_2tol = 0;
  RunningStats team_pred_err_m;
  // The same while in contact: the teammate heard (a state or an ack) within
  // the last 10 min; out of crosslink reach a prediction can only age.
  uint64_t team_contact = 0, team_contact_within_tol = 0, team_contact_within_2tol = 0;
  RunningStats team_contact_err_m;
  uint64_t state_broadcasts = 0;
  double state_broadcast_interval_s = 0;  // mean, first to last broadcast
  // With a power model: the battery over the run, and brown-outs.
  bool has_power = false;
  double battery_v_min = 0, battery_v_end = 0, soc_end = 0;
  uint32_t brown_outs = 0, low_power_entries = 0;
  int exit_code = -1;
  bool clean_shutdown = false;
  uint64_t requests = 0, waits = 0, wire_errors = 0;
  std::string last_mode;
  std::map<std::string, TaskSummary> tasks;
};

struct SimSummary {
  std::string scenario;
  uint64_t seed = 0;
  double simulated_s = 0, wall_s = 0;
  std::vector<NodeSummary> nodes;
  std::vector<StationSummary> stations;
  struct Rf {
    uint64_t transmissions = 0, receptions_ok = 0, receptions_crc_error = 0, lost_collision = 0,
             lost_half_duplex = 0, lost_injected = 0;
  } rf;
  bool ok() const;
  uint64_t total_overruns() const;
};

class Simulator {
 public:
  Simulator(Scenario scenario, SimOptions options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  // Runs the whole scenario; throws std::runtime_error on setup failures.
  const SimSummary& run();

 private:
  struct Blocked;
  struct SpiBatch;
  struct Node;

  void launch(Node& n, hal::ResetCause cause);
  void launch_process(Node& n);
  void launch_thread(Node& n);
  void launch_qemu(Node& n);
  void stop(Node& n);  // closes the link and reaps the process/thread
  void restart(Node& n, hal::ResetCause cause, const std::string& why);
  bool handshake(Node& n);
  void serve(Node& n);  // handles frames until the node waits, blocks or ends
  bool read_frame(Node& n, hal::wire::FrameView& f);
  void handle(Node& n, const hal::wire::FrameView& f);
  // A pin handshake answered through `reply` (ok or timeout), now or once the node is unblocked.
  void wait_level(Node& n, uint16_t pin, bool level, uint32_t timeout_us, std::function<void(hal::Status)> reply);
  // spi_batch_when: the transactions from b->done on, each as its own spi_xfer_when.
  void run_batch(Node& n, const std::shared_ptr<SpiBatch>& b);
  bool finish_batch_step(Node& n, SpiBatch& b, hal::Status s);
  void send(Node& n, hal::wire::Type type, const std::vector<uint8_t>& body);
  void send_wake(Node& n, uint32_t fired);
  void on_console_line(Node& n, const std::string& line);
  void finish(Node& n, const std::string& why);
  void log(const Node& n, const std::string& kind, const std::string& text);
  uint64_t next_time() const;
  uint64_t horizon(const Node& n) const;
  void attach_uhf_radio(Node& n);
  void attach_sband_radio(Node& n);
  void deliver_sband(Node& n, const SatDelivery& d);
  void attach_dosimeter(Node& n);
  void attach_log_flash(Node& n);
  void write_flash_images();
  void attach_gps(Node& n);
  void nav_report(Node& n, std::map<std::string, std::string> fields);
  uint64_t radio_base_us(const Node& k) const;
  void advance_power(Node& n, uint64_t t_us);
  void set_radio_load(Node& n, uint64_t t_us);
  void set_sband_load(Node& n, uint64_t t_us);
  // A summary plot of the run: hours, or days for runs over three days
  // (the x values are seconds / run_plot_unit()).
  plot::LinePlot run_plot(const std::string& what) const;
  double run_plot_unit() const;
  void write_power_plot() const;
  void write_nav_plot() const;
  void rtn_report(Node& n, uint64_t t_us, const orbit::Vec3& est_ecef, const orbit::Vec3& truth_ecef);
  void finish_rtn_report();
  void range_report(Node& n, std::map<std::string, std::string> fields);
  int node_of_satellite(uint32_t id) const;
  void write_range_plot() const;
  void swarm_report(Node& n, const std::string& word, std::map<std::string, std::string> fields);
  double truth_distance_m(const Node& a, size_t b, uint64_t t_us) const;
  void write_swarm_plot() const;
  void deliver_rf();
  static uint64_t fault_us(const Fault& f);
  void apply_faults();
  void power_off(Node& n, uint64_t back_on_at);
  void progress(bool final);

  Scenario scenario_;
  SimOptions opt_;
  EventLog log_;
  std::vector<std::unique_ptr<Node>> nodes_;
  std::unique_ptr<RfWorld> rf_;  // when any node has a radio or a ground station exists
  uint64_t now_us_ = 0;
  size_t next_fault_ = 0;
  uint64_t end_us_ = 0;
  SimSummary summary_;
  double wall_start_ = 0, last_progress_ = 0;
};

}  // namespace swarmsat::sim
