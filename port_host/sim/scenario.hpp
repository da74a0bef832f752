// A simulation scenario, read from JSON (docs/scenarios.md describes the
// format). Bad input is reported with the file, the field and why.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "port_host/sim/power/power_spec.hpp"

namespace swarmsat::sim {

// A truth orbit from classical elements (two-body + J2 for now; the
// high-fidelity truth arrives with the GPS issue). Absent: the node sits on a
// bench, 10 m from the next bench node, and has no path to orbit or ground.
struct OrbitSpec {
  bool present = false;
  double altitude_km = 525;  // semi-major axis − the WGS-84 equatorial radius
  double eccentricity = 0;
  double inclination_deg = 97.5;
  double raan_deg = 0;
  double arg_perigee_deg = 0;
  double true_anomaly_deg = 0;
  // "two_body_j2" (RK4, the default) or "truth": the high-fidelity model of
  // docs/truth-orbits.md (EGM96 field to gravity_degree, drag, SRP, Sun and
  // Moon), with the satellite's ballistic and SRP coefficients.
  std::string model = "two_body_j2";
  int gravity_degree = 8;
  std::string atmosphere = "harris_priester";  // or "exponential"
  double cd_area_over_mass = 2.2 * 0.01 / 4.0;  // m^2/kg
  double cr_area_over_mass = 1.4 * 0.03 / 4.0;  // m^2/kg
  // Deployment dispersion: the state from the elements plus Gaussian
  // errors per inertial axis, drawn from the scenario seed and the node's
  // index (satellites released together from one deployer).
  double dispersion_pos_m = 0;
  double dispersion_vel_mps = 0;
};

// The UHF radio's surroundings on a satellite: antenna, cables, and an
// external PA after the chip (V-R3x: ~1 W out of a +20 dBm SX1276).
struct UhfFrontEndSpec {
  double antenna_gain_dbi = 0;
  double cable_loss_db = 0.5;
  double noise_figure_db = 6;
  double external_pa_db = 0;
};

// The S-band radio (SX1280, scenario device "sx1280") on a satellite:
// antenna, cables, an external PA after the chip (V-R3x: 0.5 W = +27 dBm out
// of the chip's +13 dBm, so 14 dB), the receiver's noise figure, and the
// unit's ranging error (the master's raw result is scale * d + offset +
// noise; docs/sx1280.md). Unset ranging fields are drawn per unit from the
// node's seed (docs/scenarios.md): scale 1 + U(-1e-3, 1e-3), offset
// U(-20, 20) m, so a calibration has something to find.
struct SbandFrontEndSpec {
  double antenna_gain_dbi = 2;  // a patch
  double cable_loss_db = 0.5;
  double noise_figure_db = 6;
  double external_pa_db = 14;
  bool has_ranging_scale = false, has_ranging_offset = false;
  double ranging_scale = 1.0;
  double ranging_offset_m = 0.0;
  // The ranging noise's 1-sigma (m) whatever the link; unset: the SF/BW/SNR
  // law of Sx1280Model::RangingNoise.
  bool has_ranging_noise = false;
  double ranging_noise_m = 0.0;
};

// The GPS receiver model's settings (scenario node field "gps",
// docs/gps-model.md): noise per ECEF axis, time to first fix, the standard
// firmware's COCOM limits, and outages as [from, to) simulated seconds.
struct GpsSpec {
  double pos_sigma_m = 10.0;
  double vel_sigma_mps = 0.3;
  double ttff_s = 29.0;
  bool cocom_limits = false;
  double latency_s = 0.1;
  std::vector<std::pair<double, double>> outages;
};

struct NodeSpec {
  std::string name;
  std::string kind = "host";  // host | qemu
  std::string elf;            // qemu: the image (default: --qemu-elf)
  std::map<std::string, std::string> config;  // passed to the node in HELLO_ACK
  double battery_v = 7.6;     // fixed for now; the power model arrives later
  std::vector<std::string> devices;  // models on the node's buses: "sx1276", "sx1280", ...
  OrbitSpec orbit;
  UhfFrontEndSpec uhf;
  SbandFrontEndSpec sband;  // used with the device "sx1280"
  GpsSpec gps;  // used with the device "gps"
  // "rtn_target": another node's name; this node's NAV errors are then also
  // expressed in that node's truth RTN frame (port_host/sim/rtn_report.cpp).
  std::string rtn_target;
  // The power model (docs/power-model.md); absent: the battery is fixed at
  // battery_v and nothing is charged or drawn.
  bool has_power = false;
  power::PowerSpec power;
};

// A ground station: a site, an elevation mask, a UHF radio and the socket
// its operator tool connects to (docs/ground-station-protocol.md).
struct GroundStationSpec {
  std::string name;
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
  double min_elevation_deg = 10;
  double antenna_gain_dbi = 12;  // a small Yagi
  double cable_loss_db = 1;
  double noise_figure_db = 3;    // with a mast-head LNA
  double tx_power_dbm = 30;
  double frequency_hz = 915.6e6;
  int spreading_factor = 7;
  double bandwidth_hz = 500e3;
  int coding_rate = 8;           // 4/8
  int preamble_symbols = 8;
  std::string tool = "optional";  // required | optional | none
  double connect_timeout_s = 60;  // wall seconds to wait for a required tool
  double reply_timeout_s = 30;    // wall seconds for the tool's `done`
  double tick_s = 60;             // simulated seconds between ticks
};

// Something done to a node at a time: power removed (and restored after
// off_s), its reset line pulled, or a device holding an I2C bus's SDA low
// (docs/i2c-fault-isolation.md) until the backend's recovery frees it
// ("releasable", after `pulses` SCL pulses) or until clear_after_s
// ("latched": released by a second, internal fault i2c_sda_release).
struct Fault {
  double at_s = 0;
  std::string node;
  std::string kind;  // power_cut | reset | i2c_sda_low | i2c_sda_release
  double off_s = 10;
  uint32_t bus = 0;             // i2c: the node's bus (0: the dosimeter's)
  std::string sda = "latched";  // i2c_sda_low: latched | releasable
  uint32_t pulses = 3;          // releasable: SCL pulses until it lets go (1..64)
};

struct Scenario {
  std::string name = "unnamed";
  uint64_t seed = 1;
  double duration_s = 3600;
  std::string launch = "process";  // process | thread: how host nodes run
  std::vector<NodeSpec> nodes;
  std::vector<Fault> faults;  // sorted by time
  std::string epoch_utc = "2027-01-01T00:00:00Z";  // simulated time 0
  double epoch_jd = 2461406.5;                      // the same, as a Julian date
  std::vector<GroundStationSpec> ground_stations;
  // "rf": {"injected_loss": p}: every reception dropped with probability p on
  // top of the link physics (docs/rf-channel.md), to test protocols.
  double rf_injected_loss = 0;
};

// "YYYY-MM-DDTHH:MM:SS[.fff]Z" to a Julian date (UTC); throws on bad input.
double julian_date_from_iso8601(const std::string& utc);

// Throws std::runtime_error with a message naming the file and field.
Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const std::string& json_text, const std::string& origin);

}  // namespace swarmsat::sim
