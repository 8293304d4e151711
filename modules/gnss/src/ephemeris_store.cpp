// Ephemeris selection by validity window and health, and the signal-geometry helpers.
#include "gss/gnss/ephemeris_store.h"

#include <algorithm>
#include <cmath>

#include "gss/gnss/constants.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/signal.h"

namespace gss::gnss {

namespace {

/** Largest |t - toe| [s] for which an ephemeris is used.
 *  GPS: half the fit interval (IS-GPS-200 20.3.4.4: 4 h curve fit -> 2 h).
 *  QZSS: 2 h (RINEX writes a fit-interval *flag* for QZSS; IS-QZSS-PNT: 2 h fit, 15 min updates, so
 *        2 h is generous but keeps a satellite through a missed upload).
 *  Galileo: 4 h (Galileo OS SDD: nominal validity of the navigation data 4 h).
 *  BeiDou: 2 h (BDS-SIS-ICD: hourly updates; twice that tolerates one missed update).
 *  GLONASS: 30 min (ICD 5.1: tb every 30 min; integration error stays at metre level). */
double maxAgeKepler_s(const KeplerEphemeris& eph) {
  switch (eph.sat.sys) {
    case GnssSystem::GPS: return eph.fitInterval_h > 4.0 ? eph.fitInterval_h * 1800.0 : 7200.0;
    case GnssSystem::Galileo: return 14400.0;
    default: return 7200.0;  // QZSS, BeiDou
  }
}
constexpr double kMaxAgeGlonass_s = 1800.0;

/** Galileo health: DVS and HS bits of the signals the record's data source names (bit 0 I/NAV E1-B,
 *  bit 1 F/NAV E5a-I, bit 2 I/NAV E5b-I); health word bits 0-2 E1B DVS/HS, 3-5 E5a, 6-8 E5b. SISA
 *  ("no accuracy prediction" included) is deliberately not a health criterion. */
bool galileoHealthy(const KeplerEphemeris& eph) {
  int mask = 0;
  if (eph.dataSources & 0x1) mask |= 0x007;
  if (eph.dataSources & 0x2) mask |= 0x038;
  if (eph.dataSources & 0x4) mask |= 0x1C0;
  if (mask == 0) mask = 0x1FF;
  return (eph.health & mask) == 0;
}

bool keplerHealthy(const KeplerEphemeris& eph) {
  switch (eph.sat.sys) {
    case GnssSystem::Galileo: return galileoHealthy(eph);
    // QZSS LNAV 6-bit health: the LSB flags L1C/B only (IS-QZSS-PNT), a signal we do not use.
    case GnssSystem::QZSS: return (eph.health & 0x3E) == 0;
    default: return eph.health == 0;  // GPS LNAV 6-bit health, BeiDou SatH1
  }
}

/** Record of the wanted kind nearest to t within maxAge (scan outward from t's position in the
 *  toe-sorted vector; both scans stop at the window edge, no allocation). */
template <class Eph, class Accept>
const Eph* nearestWithin(const std::vector<Eph>& v, const GpsTime& t, Accept accept) {
  const auto it = std::lower_bound(v.begin(), v.end(), t, [](const Eph& e, const GpsTime& tt) { return e.toe < tt; });
  const Eph* after = nullptr;
  for (auto f = it; f != v.end(); ++f) {
    const int r = accept(*f, t);
    if (r < 0) break;  // beyond the window
    if (r > 0) { after = &*f; break; }
  }
  const Eph* before = nullptr;
  for (auto b = it; b != v.begin();) {
    --b;
    const int r = accept(*b, t);
    if (r < 0) break;
    if (r > 0) { before = &*b; break; }
  }
  if (!after) return before;
  if (!before) return after;
  return (after->toe - t) < (t - before->toe) ? after : before;
}

}  // namespace

void EphemerisStore::add(const NavigationData& nav) {
  if (kepler_.empty()) kepler_.resize(kMaxSatIndex);
  if (glonass_.empty()) glonass_.resize(kMaxSatIndex);
  for (const KeplerEphemeris& e : nav.kepler) {
    if (!e.sat.valid()) continue;
    auto& v = kepler_[e.sat.denseIndex()];
    const auto slotLess = [](const KeplerEphemeris& a, const KeplerEphemeris& b) {
      return a.toe < b.toe || (a.toe == b.toe && a.message < b.message);
    };
    auto pos = std::lower_bound(v.begin(), v.end(), e, slotLess);
    if (pos != v.end() && !slotLess(e, *pos)) {  // duplicate slot: keep the later transmission
      if (pos->transmissionTime < e.transmissionTime) *pos = e;
      continue;
    }
    v.insert(pos, e);
  }
  for (const GlonassEphemeris& e : nav.glonass) {
    if (!e.sat.valid()) continue;
    auto& v = glonass_[e.sat.denseIndex()];
    const auto slotLess = [](const GlonassEphemeris& a, const GlonassEphemeris& b) { return a.toe < b.toe; };
    auto pos = std::lower_bound(v.begin(), v.end(), e, slotLess);
    if (pos != v.end() && !slotLess(e, *pos)) {
      if (pos->frameTime < e.frameTime) *pos = e;
      continue;
    }
    v.insert(pos, e);
  }
  const IonoParameters& in = nav.iono;
  if (in.hasGpsKlobuchar && !iono_.hasGpsKlobuchar) {
    iono_.hasGpsKlobuchar = true;
    iono_.gpsAlpha = in.gpsAlpha;
    iono_.gpsBeta = in.gpsBeta;
  }
  if (in.hasBeidouKlobuchar && !iono_.hasBeidouKlobuchar) {
    iono_.hasBeidouKlobuchar = true;
    iono_.bdsAlpha = in.bdsAlpha;
    iono_.bdsBeta = in.bdsBeta;
  }
  if (in.hasQzssKlobuchar && !iono_.hasQzssKlobuchar) {
    iono_.hasQzssKlobuchar = true;
    iono_.qzsAlpha = in.qzsAlpha;
    iono_.qzsBeta = in.qzsBeta;
  }
  if (in.hasGalileoNequick && !iono_.hasGalileoNequick) {
    iono_.hasGalileoNequick = true;
    iono_.galileoAi = in.galileoAi;
  }
}

const KeplerEphemeris* EphemerisStore::selectKepler(SatId sat, const GpsTime& t) const {
  if (!sat.valid() || kepler_.empty() || sat.sys == GnssSystem::GLONASS) return nullptr;
  const auto& v = kepler_[sat.denseIndex()];
  if (v.empty()) return nullptr;
  const auto pick = [&](bool wantFnav) {
    return nearestWithin(v, t, [wantFnav](const KeplerEphemeris& e, const GpsTime& tt) {
      if (std::fabs(e.toe - tt) > maxAgeKepler_s(e)) return -1;
      if (e.sat.sys == GnssSystem::Galileo && (e.message == NavMessage::FNAV) != wantFnav) return 0;
      return 1;
    });
  };
  // Galileo: prefer I/NAV; fall back to F/NAV when I/NAV is absent or unhealthy.
  const KeplerEphemeris* best = pick(false);
  if (best && keplerHealthy(*best)) return best;
  if (sat.sys == GnssSystem::Galileo) {
    const KeplerEphemeris* fnav = pick(true);
    if (fnav && keplerHealthy(*fnav)) return fnav;
  }
  return nullptr;
}

const GlonassEphemeris* EphemerisStore::selectGlonass(SatId sat, const GpsTime& t) const {
  if (!sat.valid() || glonass_.empty() || sat.sys != GnssSystem::GLONASS) return nullptr;
  const auto& v = glonass_[sat.denseIndex()];
  if (v.empty()) return nullptr;
  const GlonassEphemeris* best = nearestWithin(v, t, [](const GlonassEphemeris& e, const GpsTime& tt) {
    return std::fabs(e.toe - tt) > kMaxAgeGlonass_s ? -1 : 1;
  });
  return best && best->health == 0 ? best : nullptr;
}

bool EphemerisStore::satelliteState(SatId sat, const GpsTime& t, SatelliteState& out) const {
  if (sat.sys == GnssSystem::GLONASS) {
    const GlonassEphemeris* g = selectGlonass(sat, t);
    if (!g) return false;
    out = glonassSatelliteState(*g, t);
    return true;
  }
  const KeplerEphemeris* k = selectKepler(sat, t);
  if (!k) return false;
  out = keplerSatelliteState(*k, t);
  return true;
}

double EphemerisStore::groupDelay_s(SatId sat, char band, const GpsTime& t) const {
  const KeplerEphemeris* k = selectKepler(sat, t);
  if (!k) return 0.0;
  const auto scaled = [&](double delay_s, double f_Hz) {  // delay referred to f1 scaled to band f
    const double ratio = kFreqL1_Hz / f_Hz;
    return -delay_s * ratio * ratio;
  };
  switch (sat.sys) {
    case GnssSystem::GPS:
    case GnssSystem::QZSS:
      // IS-GPS-200 20.3.3.3.3.2: dt(L1) = dt - TGD, dt(L2) = dt - gamma TGD, gamma = (f1/f2)^2.
      if (band == '1') return -k->tgd_s[0];
      if (band == '2') return scaled(k->tgd_s[0], kFreqL2_Hz);
      if (band == '5') return scaled(k->tgd_s[0], kFreqL5_Hz);
      return 0.0;
    case GnssSystem::Galileo:
      // OS SIS ICD 5.1.5: E1 user dt - BGD(E1,E5x) with the BGD of the clock's pair; E5x user
      // dt - (f1/f5x)^2 BGD(E1,E5x).
      if (band == '1') return -(k->message == NavMessage::FNAV ? k->tgd_s[0] : k->tgd_s[1]);
      if (band == '5') return scaled(k->tgd_s[0], kFreqL5_Hz);
      if (band == '7') return scaled(k->tgd_s[1], kFreqE5b_Hz);
      return 0.0;
    case GnssSystem::BeiDou:
      // BDS-SIS-ICD 5.2.4.10: the D1/D2 clock refers to B3I; B1I dt - TGD1, B2I dt - TGD2.
      if (band == '2') return -k->tgd_s[0];
      if (band == '7') return -k->tgd_s[1];
      return 0.0;
    default: return 0.0;
  }
}

std::optional<int> EphemerisStore::glonassChannel(SatId sat) const {
  if (sat.sys != GnssSystem::GLONASS || !sat.valid() || glonass_.empty()) return std::nullopt;
  const auto& v = glonass_[sat.denseIndex()];
  if (v.empty()) return std::nullopt;
  const int k = v.back().frequencyChannel;
  if (k < -7 || k > 13) return std::nullopt;
  return k;
}

std::size_t EphemerisStore::size() const {
  std::size_t n = 0;
  for (const auto& v : kepler_) n += v.size();
  for (const auto& v : glonass_) n += v.size();
  return n;
}

std::vector<SatId> EphemerisStore::satellites() const {
  std::vector<SatId> sats;
  for (int i = 0; i < int(kepler_.size()); ++i)
    if (!kepler_[i].empty() || (i < int(glonass_.size()) && !glonass_[i].empty())) sats.push_back(SatId::fromDenseIndex(i));
  return sats;
}

bool computeSignalGeometry(const EphemerisStore& store, SatId sat, const GpsTime& rxTime, double pseudorange_m,
                           SignalGeometry& out) {
  // t_tx = t_rx - P/c - dt_sat(t_tx): the clock varies by < 1e-11 s over the ~0.07 s of travel, so
  // one evaluation of the clock at t_rx - P/c and a final state at t_tx suffice.
  const GpsTime firstGuess = rxTime - pseudorange_m / kSpeedOfLight_mps;
  SatelliteState s;
  if (!store.satelliteState(sat, firstGuess, s)) return false;
  out.txTime = firstGuess - s.clockBias_s;
  return store.satelliteState(sat, out.txTime, out.sat);
}

double geometricRangeSagnac_m(const Eigen::Vector3d& satAtTx_m, const Eigen::Vector3d& rx_m) {
  // Rotating the satellite position by omega_e tau about Z, to first order: rho + omega_e/c (xs yr - ys xr).
  return (satAtTx_m - rx_m).norm() +
         kOmegaEarthGps_radps * (satAtTx_m.x() * rx_m.y() - satAtTx_m.y() * rx_m.x()) / kSpeedOfLight_mps;
}

double earthRotationRate_radps(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::Galileo: return kOmegaEarthGalileo_radps;
    case GnssSystem::BeiDou: return kOmegaEarthBeidou_radps;
    case GnssSystem::GLONASS: return kOmegaEarthGlonass_radps;
    default: return kOmegaEarthGps_radps;
  }
}

}  // namespace gss::gnss
