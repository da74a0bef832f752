// Link budget for the simulator's RF channel (issue 4, item 2; DESIGN.md §6):
// free-space path loss at the carrier, received power, thermal noise floor
// and SNR. Pure functions, dB / dBm, SI units. docs/rf-channel.md.
#pragma once

namespace swarmsat::sim::rf {

inline constexpr double kSpeedOfLight = 299792458.0;  // m/s
inline constexpr double kThermalNoiseDbmHz = -174.0;  // kT at 290 K, dBm/Hz

// 20·log10(4πd/λ), λ = c/f. Distances below 1 m are clamped to 1 m (the
// formula is a far-field one and diverges at 0).
double free_space_path_loss_db(double distance_m, double carrier_hz);

// One direction of a link, everything but the path.
struct LinkEnds {
  double tx_power_dbm = 0;       // at the transmitter's output pin
  double tx_antenna_gain_dbi = 0;
  double tx_cable_loss_db = 0;   // pin to antenna (PA, filter, connectors)
  double rx_antenna_gain_dbi = 0;
  double rx_cable_loss_db = 0;   // antenna to receiver pin
};

// Ptx + Gtx + Grx − cable losses − FSPL.
double received_power_dbm(const LinkEnds& ends, double distance_m, double carrier_hz);

// −174 dBm/Hz + 10·log10(BW) + NF.
double noise_floor_dbm(double bandwidth_hz, double noise_figure_db);

inline double snr_db(double received_dbm, double noise_dbm) { return received_dbm - noise_dbm; }

// distance / c, seconds.
inline double propagation_delay_s(double distance_m) { return distance_m / kSpeedOfLight; }

}  // namespace swarmsat::sim::rf
