// Nominal GLONASS constellation: FDMA state-vector records (PZ-90) sampled from one continuous
// orbit per satellite. See nominal_constellation.h for the elements and doc/simulator.md.
#include <cmath>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/time.h"
#include "gss/sim/nominal_constellation.h"
#include "gss/sim/random.h"

namespace gss::sim {

namespace {

using gnss::GnssSystem;
using gnss::kDegToRad;

constexpr int kSlots = 24, kPlanes = 3, kPerPlane = kSlots / kPlanes;
constexpr double kSemiMajorAxis_m = 25508.0e3;  // 19130 km altitude, period 11 h 15 min 44 s
constexpr double kInclination_deg = 64.8;
constexpr double kFirstNode_deg = 5.0;          // not a real almanac: node of plane 1 at the reference

/** FDMA channels of slots 1..24 as assigned since 2005 (antipodal slots n and n+4 of a plane share
 *  k, k in -7..6; e.g. R01 +1, R02 -4, R10 -7 as in the 2024 Nagoya broadcast file). */
constexpr int kChannelOfSlot[kSlots] = {1, -4, 5, 6, 1, -4, 5, 6, -2, -7, 0, -1,
                                        -2, -7, 0, -1, 4, -3, 3, 2, 4, -3, 3, 2};

/** GPST instants of the tb grid (UTC multiples of 30 min, as GLONASS broadcasts) covering
 *  [first - interval, last + interval]. The UTC offset of `first` is used throughout (a leap
 *  second inside a run only moves the later tb by 1 s off the UTC grid). */
std::vector<gnss::GpsTime> tbGrid(const gnss::GpsTime& first, const gnss::GpsTime& last) {
  const int64_t step = int64_t(kNominalGlonassInterval_s);
  const int64_t leap = gnss::gpsMinusUtc_s(first);
  const int64_t u0 = first.wholeSeconds() - leap - step, u1 = last.wholeSeconds() - leap + step;
  std::vector<gnss::GpsTime> grid;
  const int64_t start = (u0 >= 0 ? u0 / step : (u0 - step + 1) / step) * step;
  for (int64_t u = start; u < u1 + step; u += step) grid.push_back(gnss::GpsTime::fromSeconds(u + leap));
  return grid;
}

}  // namespace

// Walker 24/3/1: slot j of plane p at argument of latitude 45 j + 15 p deg at the reference.
gnss::SatelliteState nominalGlonassKeplerState(int slot, const gnss::GpsTime& ref, const gnss::GpsTime& t, uint64_t seed) {
  const int plane = (slot - 1) / kPerPlane, inPlane = (slot - 1) % kPerPlane;
  gnss::KeplerEphemeris k;
  k.sat = gnss::SatId(GnssSystem::GLONASS, slot);  // GLONASS GM and Earth rate in the evaluation
  const uint64_t id = uint64_t(k.sat.denseIndex());
  const double gm = gnss::gravitationalConstant_m3ps2(GnssSystem::GLONASS);
  const double we = gnss::earthRotationRate_radps(GnssSystem::GLONASS);
  const double n = std::sqrt(gm / (kSemiMajorAxis_m * kSemiMajorAxis_m * kSemiMajorAxis_m));
  const double dt = t - ref;
  k.e = 0.0005 + 0.0015 * hashUniform(seed, id, 1);
  k.omega_rad = 2.0 * gnss::kPi * hashUniform(seed, id, 2);
  k.sqrtA_sqrtm = std::sqrt(kSemiMajorAxis_m);
  k.i0_rad = kInclination_deg * kDegToRad;
  const double argLat = (45.0 * inPlane + 15.0 * plane) * kDegToRad + n * dt;
  k.m0_rad = std::remainder(argLat - k.omega_rad, 2.0 * gnss::kPi);  // nu ~ M for small e
  // Evaluated at its own toe with toe_sow = 0: Omega = Omega0 = Earth-fixed node longitude at t.
  k.omega0_rad = std::remainder((kFirstNode_deg + 120.0 * plane) * kDegToRad - we * dt, 2.0 * gnss::kPi);
  k.toe = k.toc = t;
  return gnss::keplerSatelliteState(k, t);
}

namespace {

/** `prev` moved to `toe` along its own broadcast model (the PZ-90 integration every user runs). */
gnss::GlonassEphemeris propagated(const gnss::GlonassEphemeris& prev, const gnss::GpsTime& toe) {
  const gnss::SatelliteState s = gnss::glonassSatelliteState(prev, toe);
  gnss::GlonassEphemeris g = prev;
  g.toe = toe;
  g.frameTime = toe - 900.0;
  g.pos_m = s.pos_m;
  g.vel_mps = s.vel_mps;
  g.tauN_s = s.clockBias_s;  // tauN + gammaN (toe - toe_prev): the clock stays one line
  return g;
}

}  // namespace

int nominalGlonassChannel(int slot) { return slot >= 1 && slot <= kSlots ? kChannelOfSlot[slot - 1] : 0; }

std::vector<gnss::GlonassEphemeris> makeNominalGlonass(const NominalConstellationSettings& s) {
  const std::vector<gnss::GpsTime> grid = tbGrid(s.first, s.last);
  std::vector<gnss::GlonassEphemeris> out;
  if (grid.empty()) return out;
  // Start at the tb nearest the reference, where the records equal the Kepler slot layout.
  std::size_t i0 = 0;
  for (std::size_t i = 1; i < grid.size(); ++i)
    if (std::fabs(grid[i] - s.reference) < std::fabs(grid[i0] - s.reference)) i0 = i;
  out.reserve(grid.size() * kSlots);
  for (int slot = 1; slot <= kSlots; ++slot) {
    gnss::GlonassEphemeris g0;
    g0.sat = gnss::SatId(GnssSystem::GLONASS, slot);
    const uint64_t id = uint64_t(g0.sat.denseIndex());
    const gnss::SatelliteState k = nominalGlonassKeplerState(slot, s.reference, grid[i0], s.seed);
    g0.toe = grid[i0];
    g0.frameTime = grid[i0] - 900.0;
    g0.pos_m = k.pos_m;
    g0.vel_mps = k.vel_mps;
    g0.gammaN = (hashUniform(s.seed, id, 4) - 0.5) * 2e-12;
    g0.tauN_s = (hashUniform(s.seed, id, 3) - 0.5) * 4e-4 + g0.gammaN * (grid[i0] - s.reference);
    g0.frequencyChannel = nominalGlonassChannel(slot);
    std::vector<gnss::GlonassEphemeris> sat(grid.size());
    sat[i0] = g0;
    for (std::size_t i = i0 + 1; i < grid.size(); ++i) sat[i] = propagated(sat[i - 1], grid[i]);
    for (std::size_t i = i0; i-- > 0;) sat[i] = propagated(sat[i + 1], grid[i]);
    out.insert(out.end(), sat.begin(), sat.end());
  }
  return out;
}

}  // namespace gss::sim
