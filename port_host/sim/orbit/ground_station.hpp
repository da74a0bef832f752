// A ground station for the simulator (issue 4, item 3): a site on the
// WGS-84 ellipsoid with an elevation mask and an antenna gain, and its view
// of a satellite given in ECI at a Julian date (UT1 = UTC assumed; frames.hpp).
// The UHF radio and the socket the ground tool connects to are the lead's
// wiring; this is the geometry.
#pragma once
#include <string>

#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

struct GroundStation {
  std::string name;
  double lat_deg = 0;
  double lon_deg = 0;  // east positive (Stanford is −122.1697)
  double alt_m = 0;
  double min_elevation_deg = 10.0;
  double antenna_gain_dbi = 0.0;

  Geodetic geodetic() const { return {lat_deg * kDegToRad, lon_deg * kDegToRad, alt_m}; }
  Vec3 ecef() const { return geodetic_to_ecef(geodetic()); }
  // The station's position in ECI at a Julian date (for the RF channel).
  Vec3 eci(double jd_ut1) const { return ecef_to_eci(ecef(), gmst_rad(jd_ut1)); }

  LookAngles look(Vec3 sat_eci, double jd_ut1) const {
    return look_angles(geodetic(), eci_to_ecef(sat_eci, gmst_rad(jd_ut1)));
  }
  // Above the elevation mask.
  bool visible(Vec3 sat_eci, double jd_ut1) const {
    return look(sat_eci, jd_ut1).elevation_rad >= min_elevation_deg * kDegToRad;
  }
  double range_m(Vec3 sat_eci, double jd_ut1) const { return look(sat_eci, jd_ut1).range_m; }
  double elevation_deg(Vec3 sat_eci, double jd_ut1) const {
    return look(sat_eci, jd_ut1).elevation_rad * kRadToDeg;
  }
};

}  // namespace swarmsat::sim::orbit
