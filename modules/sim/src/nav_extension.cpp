#include "gss/sim/nav_extension.h"

#include <cmath>

#include "gss/gnss/constants.h"

namespace gss::sim {

namespace {

double earthRate_radps(gnss::GnssSystem sys) {
  return sys == gnss::GnssSystem::BeiDou ? gnss::kOmegaEarthBeidou_radps : gnss::kOmegaEarthGps_radps;
}

}  // namespace

gnss::KeplerEphemeris shiftKeplerEphemeris(const gnss::KeplerEphemeris& k, int64_t shift_s) {
  gnss::KeplerEphemeris s = k;
  const double d = double(shift_s);
  s.toc += d;
  s.toe += d;
  s.transmissionTime += d;
  // The week second of toe in the system's own week (it wraps at the week boundary).
  s.toeSow_s = std::fmod(k.toeSow_s + d, gnss::kSecondsPerWeek);
  if (s.toeSow_s < 0) s.toeSow_s += gnss::kSecondsPerWeek;
  // Omega_0' - omega_e toe_sow' = Omega_0 - omega_e toe_sow keeps Omega_k (file comment).
  const double node = k.omega0_rad + earthRate_radps(k.sat.sys) * (s.toeSow_s - k.toeSow_s);
  s.omega0_rad = std::remainder(node, 2.0 * gnss::kPi);
  return s;
}

std::size_t extendBySiderealDays(gnss::NavigationData& nav, const gnss::GpsTime& first, const gnss::GpsTime& last,
                                 double margin_s) {
  const std::size_t originals = nav.kepler.size();
  const gnss::GpsTime lo = first + -margin_s, hi = last + margin_s;
  for (std::size_t i = 0; i < originals; ++i) {
    const gnss::KeplerEphemeris k = nav.kepler[i];  // copy: push_back may reallocate
    for (int dir = -1; dir <= 1; dir += 2)
      for (int64_t n = 1;; ++n) {
        const gnss::GpsTime toe = k.toe + double(dir * n) * kSiderealDayShift_s;
        if ((dir > 0 && toe > hi) || (dir < 0 && toe < lo)) break;
        if (toe < lo || toe > hi) continue;
        nav.kepler.push_back(shiftKeplerEphemeris(k, dir * n * int64_t(kSiderealDayShift_s)));
      }
  }
  return nav.kepler.size() - originals;
}

}  // namespace gss::sim
