// The Earth's gravity field for the simulator's truth orbits (issue 6, item 2;
// DESIGN.md §6): spherical harmonics to degree and order N (default 8 × 8, up
// to the 12 × 12 of the built-in table), a step above the on-board model's
// two-body + J2 (firmware/nav, thesis digest §1.3).
//
// Coefficients: EGM96 (Lemoine et al., "The Development of the Joint NASA GSFC
// and NIMA Geopotential Model EGM96", NASA/TP-1998-206861), fully normalised,
// tide-free, degrees 2..12, as distributed by NGA (file `EGM96` of the
// "egm-96spherical" archive, earth-info.nga.mil) and by ICGEM (EGM96.gfc);
// two independent public transcriptions were compared row by row (all 88
// rows equal). GM = 3.986004415e14 m³/s², R = 6378136.3 m (the model's own
// constants, not WGS-84's).
//
// Evaluation: the coefficients are de-normalised once at construction
// (C_nm = N_nm·C̄_nm, N_nm = sqrt((2 − δ_m0)(2n + 1)(n − m)!/(n + m)!); safe in
// double far beyond degree 12) and the acceleration is summed with the
// Cunningham V/W recursion (Montenbruck & Gill, Satellite Orbits, 2000,
// §3.2.4-3.2.5, eqs. 3.29-3.33). V_nm and W_nm are polynomials in x, y, z
// over powers of r, so the recursion has no singularity at the poles (unlike
// the latitude/longitude chain rule of the thesis' Eq. 12).
//
// Frames: the field is evaluated in ECEF, reached from ECI (frames.hpp: the
// true-of-date equatorial frame) by one rotation about z by GMST. Precession
// and nutation of the ECI axes, polar motion (≤ 0.5", ~15 m at the Earth's
// surface) and UT1 − UTC (≤ 0.9 s, ~0.4 km of the Earth's surface, but it
// rotates the field only) are ignored. Their effect on the acceleration is
// the tesseral field (~3e-5 m/s² at 525 km) rotated by < 1e-5 rad, i.e.
// < 1e-9 m/s², three orders below the tesseral terms that make this truth
// differ from the on-board J2 model.
#pragma once
#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::orbit {

inline constexpr double kEgm96Gm = 3.986004415e14;  // m³/s²
inline constexpr double kEgm96Radius = 6378136.3;   // m

class GravityField {
 public:
  static constexpr int kMaxDegree = 12;  // the built-in EGM96 table

  // Degree and order are clamped to [0, kMaxDegree] and order <= degree;
  // order < 0 means order = degree. Degree 0 (or 1) is the point mass.
  explicit GravityField(int degree = 8, int order = -1);

  int degree() const { return degree_; }
  int order() const { return order_; }

  // Acceleration (central term included) at an Earth-fixed position, m/s².
  Vec3 accel_ecef(Vec3 r_ecef) const;
  // The same for an ECI position at Greenwich sidereal angle `gmst`.
  Vec3 accel_eci(Vec3 r_eci, double gmst) const {
    return ecef_to_eci(accel_ecef(eci_to_ecef(r_eci, gmst)), gmst);
  }
  // Gravitational potential U (positive, GM/r for the point mass), J/kg:
  // for tests (the acceleration must be its gradient).
  double potential_ecef(Vec3 r_ecef) const;

  // The table's fully normalised EGM96 coefficients (0 outside the table;
  // C̄00 = 1, degree 1 is zero in a geocentric frame).
  static double cbar(int n, int m);
  static double sbar(int n, int m);
  // De-normalisation factor N_nm (C_nm = N_nm·C̄_nm).
  static double normalization(int n, int m);

 private:
  // V/W to degree degree_ + 1 and order order_ + 1 (M&G eq. 3.30-3.31).
  void vw(Vec3 r, double v[kMaxDegree + 2][kMaxDegree + 2], double w[kMaxDegree + 2][kMaxDegree + 2]) const;

  int degree_;
  int order_;
  double c_[kMaxDegree + 1][kMaxDegree + 1] = {};  // un-normalised, truncated
  double s_[kMaxDegree + 1][kMaxDegree + 1] = {};
};

}  // namespace swarmsat::sim::orbit
