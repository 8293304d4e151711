#pragma once
// GLONASS FDMA satellites added to the synthetic session (tests/unit/rtk/synthetic_session.h), for
// the builder's and the window's GLONASS tests.
#include <gtest/gtest.h>

#include "../rtk/synthetic_session.h"

namespace gss::graph::test_support {

using rtk::test::SyntheticSession;

/** GLONASS satellites (PRN, FDMA channel) added to the synthetic session: PRNs distinct from its
 *  GPS ones, so that SyntheticSession::ddInteger still names each satellite's integers. */
constexpr int kGlonass[4][2] = {{2, 1}, {5, -7}, {9, 6}, {16, -2}};

inline void addGlonassSatellites(SyntheticSession& s) {
  s.sats.push_back({2, 110, 60, 0.01, 4321, -1234, 12, 3});
  s.sats.push_back({5, 290, 50, 0.01, -777, 555, -9, 20});
  s.sats.push_back({9, 20, 40, 0.01, 150, 42, 3, -5});
  s.sats.push_back({16, 230, 28, 0.01, 60, -300, -1, 8});
}

/** Turns the built records of the kGlonass PRNs into GLONASS G1/G2 on their channels: the same
 *  ranges, clocks and integers, each phase in cycles of the satellite's own wavelength. */
inline void makeGlonass(SyntheticSession& s) {
  for (rtk::SatelliteRecord& r : s.store.sats)
    for (const auto& [prn, channel] : kGlonass) {
      if (r.sat.prn != prn) continue;
      const rtk::test::SyntheticSat* sat = nullptr;
      for (const auto& x : s.sats)
        if (x.prn == prn) sat = &x;
      const double gpsWavelength_m[2] = {r.wavelength_m(0), r.wavelength_m(1)};
      r.sat = gnss::SatId(gnss::GnssSystem::GLONASS, prn);
      r.glonassChannel = int8_t(channel);
      const long nr[2] = {sat->n1r, sat->n2r}, nb[2] = {sat->n1b, sat->n2b};
      for (int k = 0; k < 2; ++k) {
        rtk::SlotObservation& o = r.slot[k];
        const double lambda = r.wavelength_m(k);
        ASSERT_NE(lambda, gpsWavelength_m[k]);
        o.roverPhase_cyc = (o.roverPhase_cyc - double(nr[k])) * gpsWavelength_m[k] / lambda + double(nr[k]);
        o.basePhaseResidual_m += (lambda - gpsWavelength_m[k]) * double(nb[k]);
      }
    }
}

}  // namespace gss::graph::test_support
