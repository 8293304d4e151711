#include "gss/sim/nav_extension.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/time.h"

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

gnss::GlonassEphemeris shiftGlonassEphemeris(const gnss::GlonassEphemeris& g, int64_t shift_s) {
  gnss::GlonassEphemeris s = g;
  s.toe += double(shift_s);
  s.frameTime += double(shift_s);
  // tb is a whole quarter hour of UTC (ICD; RTKLIB rounds every GLONASS toe to one): re-anchor the
  // moved record at the nearest quarter hour along its own orbit and clock.
  constexpr int64_t kQuarterHour_s = 900;
  const int64_t leap = gnss::gpsMinusUtc_s(s.toe);
  const int64_t utc = s.toe.wholeSeconds() - leap + kQuarterHour_s / 2;
  const int64_t tbUtc = (utc >= 0 ? utc / kQuarterHour_s : (utc - kQuarterHour_s + 1) / kQuarterHour_s) * kQuarterHour_s;
  const gnss::GpsTime tb = gnss::GpsTime::fromSeconds(tbUtc + leap);
  if (tb - s.toe == 0.0) return s;
  const gnss::SatelliteState at = gnss::glonassSatelliteState(s, tb);
  s.pos_m = at.pos_m;
  s.vel_mps = at.vel_mps;
  s.tauN_s = at.clockBias_s;
  s.frameTime += tb - s.toe;
  s.toe = tb;
  return s;
}

namespace {

/** Whether `sat` already has a record within `window_s` of `toe` (records sorted by satellite, toe). */
bool hasGlonassRecordNear(const std::vector<gnss::GlonassEphemeris>& sorted, gnss::SatId sat, const gnss::GpsTime& toe,
                          double window_s) {
  const auto lo = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(sat, toe + -window_s),
                                   [](const gnss::GlonassEphemeris& g, const std::pair<gnss::SatId, gnss::GpsTime>& k) {
                                     return g.sat < k.first || (g.sat == k.first && g.toe < k.second);
                                   });
  return lo != sorted.end() && lo->sat == sat && std::fabs(lo->toe - toe) <= window_s;
}

/** GLONASS part of extendBySiderealDays: one batch per shift, nearest shifts first; a copy goes
 *  in only where the satellite has no record of another batch (original or earlier copy) within
 *  2 x 30 min, so the store never alternates between records of different days. */
std::size_t extendGlonass(std::vector<gnss::GlonassEphemeris>& recs, const gnss::GpsTime& lo, const gnss::GpsTime& hi) {
  if (recs.empty()) return 0;
  const auto bySatToe = [](const gnss::GlonassEphemeris& a, const gnss::GlonassEphemeris& b) {
    return a.sat < b.sat || (a.sat == b.sat && a.toe < b.toe);
  };
  const std::vector<gnss::GlonassEphemeris> originals = recs;
  std::vector<gnss::GlonassEphemeris> sorted = recs;
  std::sort(sorted.begin(), sorted.end(), bySatToe);
  const auto [first, last] = std::minmax_element(originals.begin(), originals.end(),
                                                 [](const auto& a, const auto& b) { return a.toe < b.toe; });
  const double reach_s = std::max(hi - first->toe, last->toe - lo);
  const int64_t maxDays = int64_t(std::ceil(std::fabs(reach_s) / kSiderealDayShift_s)) + 1;
  std::size_t added = 0;
  std::vector<gnss::GlonassEphemeris> batch;
  for (int64_t n = 1; n <= maxDays; ++n)
    for (int dir = -1; dir <= 1; dir += 2) {
      const int64_t shift = dir * n * int64_t(kSiderealDayShift_s);
      batch.clear();
      for (const gnss::GlonassEphemeris& g : originals) {
        const gnss::GpsTime rough = g.toe + double(shift);
        if (rough < lo + -900.0 || rough > hi + 900.0) continue;  // cheap test before re-anchoring
        const gnss::GlonassEphemeris copy = shiftGlonassEphemeris(g, shift);
        if (copy.toe < lo || copy.toe > hi || hasGlonassRecordNear(sorted, g.sat, copy.toe, 3600.0)) continue;
        batch.push_back(copy);
      }
      for (const gnss::GlonassEphemeris& g : batch) {
        sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), g, bySatToe), g);
        recs.push_back(g);
      }
      added += batch.size();
    }
  return added;
}

}  // namespace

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
  const std::size_t glonass = extendGlonass(nav.glonass, lo, hi);
  return nav.kepler.size() - originals + glonass;
}

}  // namespace gss::sim
