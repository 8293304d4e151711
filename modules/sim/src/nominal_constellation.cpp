#include "gss/sim/nominal_constellation.h"

#include <cmath>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/orbit.h"
#include "gss/sim/random.h"

namespace gss::sim {

namespace {

using gnss::GnssSystem;
using gnss::kDegToRad;

struct Slot {
  int prn;
  double node_deg;    ///< longitude of the ascending node at the reference epoch
  double argLat_deg;  ///< argument of latitude at the reference epoch
};

struct Shell {
  GnssSystem sys;
  double a_m, incl_deg, nodeRate_radps;
  std::vector<Slot> slots;
};

/** GPS baseline 24-slot constellation (SPS PS 2008 table 3.2-1: plane node, slot argument of latitude). */
Shell gpsShell() {
  const double planes[6] = {272.847, 332.847, 32.847, 92.847, 152.847, 212.847};
  const double argLat[6][4] = {{268.126, 161.786, 11.676, 41.806},  {80.956, 173.336, 309.976, 204.376},
                               {111.876, 11.796, 339.666, 241.556}, {135.226, 265.446, 35.156, 167.356},
                               {197.046, 302.596, 66.066, 333.686}, {238.886, 345.226, 105.206, 135.346}};
  Shell s{GnssSystem::GPS, 26559.7e3, 55.0, -8.0e-9, {}};
  for (int p = 0; p < 6; ++p)
    for (int k = 0; k < 4; ++k) s.slots.push_back({p * 4 + k + 1, planes[p], argLat[p][k]});
  return s;
}

/** Walker t/p/f: plane j node 360 j/p, satellite k of plane j at 360 k p/t + 360 f j/t. */
Shell walkerShell(GnssSystem sys, double a_m, double incl_deg, int t, int p, int f, int firstPrn, double node0_deg) {
  Shell s{sys, a_m, incl_deg, -7.5e-9, {}};
  const int perPlane = t / p;
  for (int j = 0; j < p; ++j)
    for (int k = 0; k < perPlane; ++k)
      s.slots.push_back({firstPrn + j * perPlane + k, node0_deg + 360.0 * j / p,
                         360.0 * k / perPlane + 360.0 * f * j / t});
  return s;
}

double wrapPi(double a) { return std::remainder(a, 2.0 * gnss::kPi); }

gnss::KeplerEphemeris makeRecord(const Shell& sh, const Slot& slot, const gnss::GpsTime& ref, const gnss::GpsTime& toe,
                                 uint64_t seed, int iod) {
  gnss::KeplerEphemeris k;
  k.sat = gnss::SatId(sh.sys, slot.prn);
  k.message = sh.sys == GnssSystem::Galileo ? gnss::NavMessage::INAV
              : sh.sys == GnssSystem::BeiDou ? gnss::NavMessage::D1
                                             : gnss::NavMessage::LNAV;
  const uint64_t id = uint64_t(k.sat.denseIndex());
  k.e = 0.001 + 0.009 * hashUniform(seed, id, 1);
  k.omega_rad = wrapPi(2.0 * gnss::kPi * hashUniform(seed, id, 2));
  k.sqrtA_sqrtm = std::sqrt(sh.a_m);
  k.i0_rad = sh.incl_deg * kDegToRad;
  k.omegaDot_radps = sh.nodeRate_radps;
  const double gm = gnss::gravitationalConstant_m3ps2(sh.sys);
  const double n = std::sqrt(gm / (sh.a_m * sh.a_m * sh.a_m));
  const double dt = toe - ref;
  // Mean anomaly from the argument of latitude (u = omega + nu, nu ~ M for small e).
  k.m0_rad = wrapPi(slot.argLat_deg * kDegToRad - k.omega_rad + n * dt);
  // Node longitude L(t) = L_ref + (OmegaDot - OmegaE)(t - ref); the broadcast model evaluates
  // Omega0 + (OmegaDot - OmegaE) tk - OmegaE toe_sow, so Omega0 = L(toe) + OmegaE toe_sow.
  const bool bds = sh.sys == GnssSystem::BeiDou;
  const gnss::GpsTime toeSys = toe + (bds ? gnss::kBdtMinusGpst_s : 0.0);
  k.toeSow_s = toeSys.tow_s();
  const double we = gnss::earthRotationRate_radps(sh.sys);
  k.omega0_rad = wrapPi(slot.node_deg * kDegToRad + (sh.nodeRate_radps - we) * dt + we * k.toeSow_s);
  k.toe = toe;
  k.toc = toe;
  k.transmissionTime = toe - 1800.0;
  const double af0Ref = (hashUniform(seed, id, 3) - 0.5) * 1e-3;
  k.af1_sps = (hashUniform(seed, id, 4) - 0.5) * 2e-11;
  k.af0_s = af0Ref + k.af1_sps * dt;
  k.iode = iod % 256;
  k.iodc = iod % 256;
  k.accuracy_m = sh.sys == GnssSystem::Galileo ? 3.12 : 2.0;
  k.dataSources = sh.sys == GnssSystem::Galileo ? 517 : 0;  // I/NAV E1-B + E5b (what RTKLIB wants)
  k.fitInterval_h = 4.0;
  return k;
}

}  // namespace

gnss::NavigationData makeNominalNavigation(const NominalConstellationSettings& s) {
  std::vector<Shell> shells;
  if (s.systems & gnss::systemBit(GnssSystem::GPS)) shells.push_back(gpsShell());
  if (s.systems & gnss::systemBit(GnssSystem::Galileo))
    shells.push_back(walkerShell(GnssSystem::Galileo, 29600.3e3, 56.0, 24, 3, 1, 1, 25.0));
  if (s.systems & gnss::systemBit(GnssSystem::BeiDou))
    shells.push_back(walkerShell(GnssSystem::BeiDou, 27906.1e3, 55.0, 24, 3, 1, 19, 65.0));
  gnss::NavigationData nav;
  const double step = s.recordInterval_s;
  // toe on whole multiples of the interval (in GPST seconds), covering [first - step, last + step].
  const int64_t t0 = int64_t(std::floor(double(s.first.wholeSeconds()) / step)) * int64_t(step) - int64_t(step);
  const int64_t t1 = s.last.wholeSeconds() + int64_t(step);
  int iod = 1;
  for (int64_t t = t0; t <= t1; t += int64_t(step), ++iod)
    for (const Shell& sh : shells)
      for (const Slot& slot : sh.slots) nav.kepler.push_back(makeRecord(sh, slot, s.reference, gnss::GpsTime::fromSeconds(t), s.seed, iod));
  if (s.systems & gnss::systemBit(GnssSystem::GLONASS)) nav.glonass = makeNominalGlonass(s);
  // A typical broadcast Klobuchar set (moderate solar activity).
  nav.iono.hasGpsKlobuchar = true;
  nav.iono.gpsAlpha = {1.1176e-08, 1.4901e-08, -5.9605e-08, -1.1921e-07};
  nav.iono.gpsBeta = {9.0112e+04, 1.6384e+04, -1.9661e+05, -6.5536e+04};
  nav.leapSeconds = 18;
  return nav;
}

}  // namespace gss::sim
