// Body-mounted solar cells on a 1U cube (issue 5, item 1).
//
// Per face i with outward normal n_i (body axes), area A_i and cell
// efficiency η_i, for the Sun's unit direction s (body axes):
//   P_i = S · A_i · η_i · max(0, n_i · s)
//   P_cells = (1 − eclipse) · Σ P_i
//   P_out   = P_cells · η_mppt · derate        (what the charger can deliver)
// with S = 1361 W/m² at 1 AU (the total solar irradiance, Kopp & Lean 2011,
// GRL 38 L01706), scaled by (1 AU / r)² when `scale_with_sun_distance`
// (±3.4 % over a year).
//
// Defaults (docs/power-model.md, "Solar array"): every face carries two
// 26.6 cm² triple-junction cells (Spectrolab XTJ Prime's cell size is
// 26.62 cm² [ds?]; two of them fill a 1U face, as on common 1U panels)
// at 28 % (below the cells' ~29.5–30.7 % beginning-of-life rating at 28 °C
// [ds?], for on-orbit temperature, cover glass and wiring), and the charger's
// MPPT tracks at 90 % [assumption]. 2.03 W per face at normal incidence.
//
// Not modelled: Earth albedo and infrared, the cells' faster-than-cosine
// fall-off at grazing incidence (cover glass reflection), temperature,
// degradation, partial shading by antennas, string mismatch. `derate` is a
// plain multiplier standing in for such effects (default 1: none).
#pragma once
#include <array>

#include "port_host/sim/orbit/frames.hpp"

namespace swarmsat::sim::power {

using orbit::Vec3;

struct FaceSpec {
  double area_cm2 = 2 * 26.6;  // cell area on the face
  double efficiency = 0.28;
};

struct SolarArraySpec {
  // Faces in the order +X, −X, +Y, −Y, +Z, −Z (outward normals).
  std::array<FaceSpec, 6> faces{};
  double solar_constant_w_m2 = 1361.0;  // at 1 AU
  bool scale_with_sun_distance = true;
  double mppt_efficiency = 0.9;
  // Multiplier on the output, a stand-in for effects not modelled (1 = none;
  // docs/power-model.md, "Tumbling and the V-R3x observation").
  double derate = 1.0;
};

class SolarArray {
 public:
  explicit SolarArray(const SolarArraySpec& spec) : spec_(spec) {}

  static Vec3 face_normal(int face);  // 0..5 as in SolarArraySpec::faces
  static const char* face_name(int face);  // "+X" ...

  // Irradiance on a surface facing the Sun, W/m², at a Sun distance.
  double irradiance_w_m2(double sun_distance_m) const;
  // P_i for the Sun's direction in body axes (need not be unit), unshadowed.
  double face_power_w(int face, Vec3 sun_body, double sun_distance_m) const;
  // P_cells: the sum over faces times (1 − eclipse).
  double cell_power_w(Vec3 sun_body, double eclipse, double sun_distance_m) const;
  // P_out: P_cells · η_mppt · derate.
  double output_power_w(Vec3 sun_body, double eclipse, double sun_distance_m) const;

  const SolarArraySpec& spec() const { return spec_; }

 private:
  SolarArraySpec spec_;
};

}  // namespace swarmsat::sim::power
