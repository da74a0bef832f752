#include "port_host/sim/rf/link_budget.hpp"

#include <algorithm>
#include <cmath>

namespace swarmsat::sim::rf {

double free_space_path_loss_db(double distance_m, double carrier_hz) {
  constexpr double kPi = 3.14159265358979323846;
  const double d = std::max(distance_m, 1.0);
  const double lambda = kSpeedOfLight / carrier_hz;
  return 20.0 * std::log10(4.0 * kPi * d / lambda);
}

double received_power_dbm(const LinkEnds& e, double distance_m, double carrier_hz) {
  return e.tx_power_dbm + e.tx_antenna_gain_dbi + e.rx_antenna_gain_dbi - e.tx_cable_loss_db -
         e.rx_cable_loss_db - free_space_path_loss_db(distance_m, carrier_hz);
}

double noise_floor_dbm(double bandwidth_hz, double noise_figure_db) {
  return kThermalNoiseDbmHz + 10.0 * std::log10(bandwidth_hz) + noise_figure_db;
}

}  // namespace swarmsat::sim::rf
