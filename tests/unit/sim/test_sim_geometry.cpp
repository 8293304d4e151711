// Noise-free simulated observations against our own independent model: code minus the modelled
// range (emission time from the code itself, Sagnac) is exactly clocks + group delay + atmosphere;
// phase minus code is -2 I + lambda N with an integer N; Doppler matches the phase rate.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "gss/gnss/atmosphere.h"
#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/signal.h"
#include "gss/sim/receiver_simulator.h"
#include "sim_test_util.h"

using namespace gss;

namespace {

sim::ReceiverSettings noiseFree(double clock_s) {
  sim::ReceiverSettings r;
  r.noise.codeZenith_m = r.noise.phaseZenith_m = r.noise.dopplerZenith_Hz = 0;
  r.noise.codeMultipath_m = r.noise.phaseMultipath_m = 0;
  r.clock.offset_s = clock_s;
  r.clock.drift_sps = 0;
  return r;
}

sim::SignalSet gpsGal() {
  sim::SignalSet s;
  s.systems = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(gnss::GnssSystem::Galileo);
  s.codes[0] = {{'1', 'C'}, {'2', 'W'}};
  s.codes[std::size_t(gnss::GnssSystem::Galileo)] = {{'1', 'C'}, {'7', 'Q'}};
  return s;
}

}  // namespace

TEST(SimGeometry, NoiseFreeCodeMinusModelledRangeIsClockPlusAtmosphere) {
  const gnss::NavigationData nav = sim::test::nominalNav();
  const gnss::EphemerisStore store(nav);
  const Eigen::Vector3d base = gnss::geodeticToEcef({35.0 * gnss::kDegToRad, 137.0 * gnss::kDegToRad, 50.0});
  const double clock_s = 3.2e-4;  // a large receiver clock offset: the emission time must account for it
  sim::ReceiverSimulator rx(store, gpsGal(), sim::AtmosphereSettings{}, base, noiseFree(clock_s), 7, 1);
  const sim::StaticTrajectory traj(base, 0.0);
  sim::FaultLog log;
  gnss::ObservationEpoch ep;
  sim::TrajectoryState truth;
  const gnss::BroadcastIonosphere iono(nav.iono);
  const gnss::Geodetic geo = gnss::ecefToGeodetic(base);
  int checked = 0;
  for (int k = 0; k < 3; ++k) {
    const gnss::GpsTime tag = sim::test::testStart() + 600.0 * k;
    ASSERT_TRUE(rx.simulate(tag, k ? 600.0 : 0.0, traj, {}, log, ep, truth));
    EXPECT_LT((truth.pos_m - base).norm(), 1e-9);
    for (const auto& so : ep.satellites) {
      for (auto* sig = ep.begin(so); sig != ep.end(so); ++sig) {
        gnss::SignalGeometry g;
        ASSERT_TRUE(gnss::computeSignalGeometry(store, so.sat, tag, sig->pseudorange_m, g));
        const double rho = gnss::geometricRangeSagnac_m(g.sat.pos_m, base);
        const gnss::AzEl azel = gnss::azimuthElevation(geo, base, g.sat.pos_m);
        const double f = gnss::carrierFrequency_Hz(so.sat.sys, sig->code.band);
        const double I = iono.delay(so.sat.sys, f, geo, azel, tag - clock_s).delay_m;
        const double T = gnss::saastamoinenSlantDelay_m(geo, azel.el_rad);
        const double gd = store.groupDelay_s(so.sat, sig->code.band, g.txTime);
        const double clocks = gnss::kSpeedOfLight_mps * (clock_s - g.sat.clockBias_s - gd);
        EXPECT_NEAR(sig->pseudorange_m - rho, clocks + T + I, 1e-3) << so.sat.toString() << " " << sig->code.toString();
        EXPECT_GT(T, 2.0);
        EXPECT_GT(I, 0.5);
        // Phase - code = -2 I + lambda N (+ the group delay of the code): N is an integer.
        const double lambda = gnss::kSpeedOfLight_mps / f;
        const double n = (sig->carrierPhase_cyc * lambda - sig->pseudorange_m + 2 * I - gnss::kSpeedOfLight_mps * gd) / lambda;
        EXPECT_NEAR(n, std::round(n), 2e-3) << so.sat.toString();
        EXPECT_EQ(sig->lli & gnss::kLliSlip, k == 0 ? gnss::kLliSlip : 0);  // new arcs only at the start
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 60);
}

TEST(SimGeometry, DopplerMatchesPhaseRate) {
  const gnss::NavigationData nav = sim::test::nominalNav();
  const gnss::EphemerisStore store(nav);
  const Eigen::Vector3d start = gnss::geodeticToEcef({48.78 * gnss::kDegToRad, 9.18 * gnss::kDegToRad, 300.0});
  sim::ReceiverSettings set = noiseFree(0.0);
  set.clock.drift_sps = 2e-9;  // the receiver clock drift enters the Doppler too
  sim::ReceiverSimulator rx(store, gpsGal(), sim::AtmosphereSettings{}, start, set, 7, 1);
  const sim::LoopTrajectory traj(start, sim::test::testStart(), 100.0, 15.0);
  sim::FaultLog log;
  gnss::ObservationEpoch e0, e1;
  sim::TrajectoryState t0, t1;
  const double dt = 0.1;
  ASSERT_TRUE(rx.simulate(sim::test::testStart(), 0.0, traj, {}, log, e0, t0));
  ASSERT_TRUE(rx.simulate(sim::test::testStart() + dt, dt, traj, {}, log, e1, t1));
  int checked = 0;
  for (const auto& s1 : e1.satellites) {
    const auto* s0 = e0.find(s1.sat);
    if (!s0) continue;
    for (auto* a = e1.begin(s1); a != e1.end(s1); ++a) {
      const auto* b = e0.find(*s0, a->code);
      ASSERT_NE(b, nullptr);
      const double phaseRate = (a->carrierPhase_cyc - b->carrierPhase_cyc) / dt;
      // -D is the range rate in cycles; the mid-interval Doppler is the mean of both ends.
      EXPECT_NEAR(-0.5 * (a->doppler_Hz + b->doppler_Hz), phaseRate, 0.05) << s1.sat.toString();
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}
