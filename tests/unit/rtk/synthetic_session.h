#pragma once
// A noise-free (or lightly noisy) rover/base session built directly as a MeasurementStore: GPS
// satellites on slowly rotating lines of sight, L1/L2, known integer ambiguities and receiver
// clocks. The model matches the filter's: range from geometricRangeSagnac_m, no atmosphere.
#include <cmath>
#include <random>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/geodesy.h"
#include "gss/rtk/measurement_store.h"

namespace gss::rtk::test {

struct SyntheticSat {
  int prn;
  double az0_deg, el0_deg;  // line of sight at t = 0
  double azRate_degps;      // slow apparent motion
  long n1r, n2r, n1b, n2b;  // integer ambiguities of rover and base on L1, L2
};

struct SyntheticSession {
  Eigen::Vector3d base, rover;
  std::vector<SyntheticSat> sats;
  MeasurementStore store;
  double codeNoise_m = 0.0, phaseNoise_m = 0.0;
  /** Epoch interval [s], and the rover phase noise's lag-1 correlation (AR(1) per satellite and
   *  band, stationary sigma phaseNoise_m; 0: white). */
  double interval_s = 1.0, phaseNoiseCorrelation = 0.0;

  static Eigen::Vector3d satPosition(const Eigen::Vector3d& base, double az_deg, double el_deg) {
    const gnss::Geodetic g = gnss::ecefToGeodetic(base);
    const Eigen::Matrix3d R = gnss::ecefToEnuRotation(g);  // enu = R (ecef - o)
    const double az = az_deg * gnss::kDegToRad, el = el_deg * gnss::kDegToRad;
    const Eigen::Vector3d enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    return base + R.transpose() * enu * 2.2e7;
  }

  /** Builds `epochs` epochs every interval_s; `visible(epoch, satIndex)` decides visibility. */
  template <class Visible>
  void build(int epochs, Visible visible, unsigned seed = 1) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    store = MeasurementStore{};
    store.basePosition_m = base;
    store.numFrequencies = 2;
    const double f[2] = {gnss::kFreqL1_Hz, gnss::kFreqL2_Hz};
    std::vector<double> phaseNoise(2 * sats.size(), 0.0);
    const double rho = phaseNoiseCorrelation, innovation = std::sqrt(1.0 - rho * rho);
    if (rho != 0.0)  // (white noise draws the same numbers as before)
      for (double& x : phaseNoise) x = nd(rng);
    for (int e = 0; e < epochs; ++e) {
      EpochRecord rec;
      rec.time = gnss::GpsTime::fromWeekTow(2300, 3600.0 + e * interval_s);
      rec.solutionTime = rec.time;
      rec.sppOk = true;
      rec.sppRedundant = true;
      rec.sppPosition_m = rover + Eigen::Vector3d(1.5, -2.0, 3.0);  // a few metres off, as SPP
      rec.firstSat = uint32_t(store.sats.size());
      const double clkR = 1234.5 + 0.3 * e, clkB = -88.0 - 0.1 * e;  // receiver clocks [m]
      for (std::size_t i = 0; i < sats.size(); ++i) {
        if (!visible(e, int(i))) continue;
        const SyntheticSat& s = sats[i];
        SatelliteRecord r;
        r.sat = gnss::SatId(gnss::GnssSystem::GPS, s.prn);
        const double el = s.el0_deg, az = s.az0_deg + s.azRate_degps * e;
        r.el_rad = float(el * gnss::kDegToRad);
        r.az_rad = float(az * gnss::kDegToRad);
        r.satPos_m = satPosition(base, az, el);
        const double rr = gnss::geometricRangeSagnac_m(r.satPos_m, rover);
        const double rb = gnss::geometricRangeSagnac_m(r.satPos_m, base);
        const long nr[2] = {s.n1r, s.n2r}, nb[2] = {s.n1b, s.n2b};
        for (int k = 0; k < 2; ++k) {
          const double lambda = gnss::kSpeedOfLight_mps / f[k];
          SlotObservation& o = r.slot[k];
          double& x = phaseNoise[2 * i + std::size_t(k)];
          const double noise = rho == 0.0 ? nd(rng) : x;
          if (rho != 0.0) x = rho * x + innovation * nd(rng);
          o.roverPhase_cyc = (rr + clkR + phaseNoise_m * noise) / lambda + double(nr[k]);
          o.roverCode_m = rr + clkR + codeNoise_m * nd(rng);
          o.basePhaseResidual_m = lambda * double(nb[k]) + clkB;
          o.baseCodeResidual_m = clkB;
          (void)rb;
        }
        store.sats.push_back(r);
      }
      rec.numSats = uint16_t(store.sats.size() - rec.firstSat);
      store.epochs.push_back(rec);
    }
  }

  static SyntheticSession standard() {
    SyntheticSession s;
    s.base = Eigen::Vector3d(-3817681.1213, 3562839.4311, 3650159.1593);
    const gnss::Geodetic g = gnss::ecefToGeodetic(s.base);
    s.rover = s.base + gnss::ecefToEnuRotation(g).transpose() * Eigen::Vector3d(800.0, 300.0, 5.0);
    s.sats = {{3, 10, 75, 0.01, 1000, 800, 37, -12}, {7, 80, 55, 0.01, -500, 40, 7, 9},
              {11, 170, 45, 0.01, 250, 250, -3, 17}, {14, 250, 35, 0.01, 77, -61, 5, 5},
              {19, 320, 30, 0.01, -42, 12, 0, 3},    {24, 40, 22, 0.01, 900, 100, 11, -4},
              {28, 200, 18, 0.01, 13, 31, -7, 2}};
    return s;
  }

  /** True DD integer (rover - base, sat - ref) on slot k. */
  long ddInteger(int prnSat, int prnRef, int k) const {
    auto sd = [&](int prn) {
      for (const auto& s : sats)
        if (s.prn == prn) return k == 0 ? s.n1r - s.n1b : s.n2r - s.n2b;
      return 0L;
    };
    return sd(prnSat) - sd(prnRef);
  }
};

}  // namespace gss::rtk::test
