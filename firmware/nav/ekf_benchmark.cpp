#include "firmware/nav/ekf_benchmark.hpp"

#include <cmath>

#include "firmware/nav/constants.hpp"
#include "firmware/nav/orbit_ekf.hpp"
#include "firmware/nav/solar_system.hpp"

namespace swarmsat::nav {
namespace {

// A small LCG: the fixes' noise, the same on every target.
struct Lcg {
  uint32_t s = 12345;
  float next() {  // roughly uniform in [-1, 1)
    s = s * 1664525u + 1013904223u;
    return static_cast<float>(static_cast<int32_t>(s)) * (1.0f / 2147483648.0f);
  }
};

}  // namespace

double run_ekf_benchmark(uint32_t steps) {
  const double a = kEarthRadius + 525e3, vc = std::sqrt(kMuEarth / a), inc = 97.5 * kPi / 180;
  const Vec3 r0{a, 0, 0}, v0{0, vc * std::cos(inc), vc * std::sin(inc)};
  OrbitEkf<float> f;
  f.initialise(0, r0, v0, true);
  // The Sun and Moon move ~1 deg and ~13 deg a day: refreshed once a minute
  // by the nav task, so not part of the per-second step.
  const ForceEnv env{sun_position(2461406.5), moon_position(2461406.5)};
  Lcg noise;
  // Fixes scattered (10 m, 1 m/s) about the filter's own prediction: the
  // cheapest data that exercises every update; the harness stays out of the
  // count as far as it can (a few float operations and six double adds).
  for (uint32_t k = 1; k <= steps; ++k) {
    f.predict_to(static_cast<double>(k), env);
    const Vec3 r = f.position() + Vec3f{10 * noise.next(), 10 * noise.next(), 10 * noise.next()}.as<double>();
    const Vec3 v = f.velocity() + Vec3f{noise.next(), noise.next(), noise.next()}.as<double>();
    (void)f.update(r, &v);
  }
  return f.position().x + f.position().y + f.position().z + f.velocity().x;
}

}  // namespace swarmsat::nav
