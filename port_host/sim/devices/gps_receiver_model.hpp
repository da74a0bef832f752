// The SkyTraq S1216 GPS receiver as the node's UART sees it (issue 6 item
// 3; hardware-facts.md §4): powered by EN_GPS, silent while off; a second
// after power-on it talks at 1 Hz, time valid after half the time to first
// fix and a fix after all of it; NMEA (GGA, GSA, RMC) by default, the binary
// navigation message 0xA8 once the node sends "configure message type:
// binary" (0x09), every binary command answered with ACK 0x83 or NACK 0x84.
// Fixes are the truth (the simulator's orbit, ECEF) plus Gaussian noise;
// outages (a tumble shading the antenna) and the standard firmware's COCOM
// limits (no fix above 18 km or 515 m/s) give epochs without a fix. Each
// epoch's bytes arrive `latency_s` after the GPS second plus their time on
// the wire at the configured baud. docs/gps-model.md.
#pragma once
#include <cstdint>
#include <functional>
#include <random>
#include <utility>
#include <vector>

#include "port_host/sim/devices/device_model.hpp"
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim {

// GPS time against the simulator's UTC: seconds since 1980-01-06T00:00Z,
// running 18 leap seconds ahead of UTC (since 2017-01-01).
inline constexpr double kGpsEpochJd = 2444244.5;
inline constexpr int kGpsUtcLeapSeconds = 18;
constexpr double gps_seconds_of_jd(double jd_utc) { return (jd_utc - kGpsEpochJd) * 86400.0 + kGpsUtcLeapSeconds; }
constexpr double jd_of_gps_seconds(double gps_s) { return kGpsEpochJd + (gps_s - kGpsUtcLeapSeconds) / 86400.0; }

struct GpsReceiverConfig {
  double pos_sigma_m = 10.0;   // per axis, ECEF (the thesis' 10 m; AeroCube-4 measured ~20 m)
  double vel_sigma_mps = 0.3;  // per axis (the thesis' 30 cm/s case)
  double ttff_s = 29.0;        // cold start (S1216 datasheet)
  bool cocom_limits = false;   // true: the standard firmware, no fix in orbit
  double latency_s = 0.1;      // the epoch's output starts this long after the GPS second
  uint32_t baud = 9600;        // the receiver's default
  std::vector<std::pair<double, double>> outages;  // [from, to) simulated seconds without a fix
  uint64_t seed = 1;
};

struct GpsTruth {
  orbit::Vec3 r_ecef;  // m
  orbit::Vec3 v_ecef;  // m/s
  double jd_utc = 0;   // of the epoch
};

struct GpsReceiverStats {
  uint64_t epochs = 0, fixes = 0, no_fix = 0, bytes = 0, commands = 0, acks = 0, nacks = 0;
};

class GpsReceiverModel final : public TimedModel {
 public:
  // truth(t_us) gives the antenna's state at simulated time t_us; out(t_us,
  // bytes) hands bytes to the node's UART at t_us.
  using TruthFn = std::function<GpsTruth(uint64_t t_us)>;
  using OutFn = std::function<void(uint64_t t_us, const std::vector<uint8_t>& bytes)>;
  GpsReceiverModel(const GpsReceiverConfig& cfg, TruthFn truth, OutFn out);

  void set_power(uint64_t t_us, bool on);
  bool powered() const { return on_; }
  // Bytes the node wrote to the receiver (binary commands; NMEA input ignored).
  void receive(uint64_t t_us, const uint8_t* data, size_t len);

  uint64_t next_event_us() const override;
  void advance_to(uint64_t now_us) override;

  bool binary_output() const { return binary_; }
  const GpsReceiverStats& stats() const { return stats_; }
  // Called for every epoch with a fix: its GPS time and how far the output
  // is from the truth (what the on-board filter has to beat).
  struct FixError {
    double gps_s = 0;
    double pos_err_m = 0;
    double vel_err_mps = 0;
  };
  void set_fix_listener(std::function<void(const FixError&)> f) { fix_listener_ = std::move(f); }

  // The frames, for tests and tools.
  static std::vector<uint8_t> binary_frame(const std::vector<uint8_t>& payload);
  static std::string nmea_sentence(const std::string& body);  // "$" body "*hh\r\n"

 private:
  void emit_epoch(uint64_t epoch_us);
  void reply(uint64_t t_us, uint8_t id, bool ack);
  void queue(uint64_t t_us, std::vector<uint8_t> bytes);
  uint64_t wire_us(size_t bytes) const;

  GpsReceiverConfig cfg_;
  TruthFn truth_;
  OutFn out_;
  std::function<void(const FixError&)> fix_listener_;
  std::mt19937_64 rng_;
  bool on_ = false;
  uint64_t on_since_us_ = 0;
  uint64_t next_epoch_us_ = kNoEvent;
  bool binary_ = false;
  std::vector<uint8_t> rx_;  // partial command from the node
  std::vector<std::pair<uint64_t, std::vector<uint8_t>>> pending_;  // output by time
  GpsReceiverStats stats_;
};

}  // namespace swarmsat::sim
