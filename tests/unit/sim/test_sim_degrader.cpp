// Degrader on the Spirent rover: without canyons, noise or slips, losses of lock only change the
// phase by whole cycles (with LLI), codes stay untouched; with canyons, satellites disappear.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/sim/degrader.h"
#include "sim_test_util.h"
#include "test_paths.h"

using namespace gss;

TEST(SimDegrader, LossesOfLockAddWholeCyclesWithLli) {
  GSS_REQUIRE_DATASET(rover, "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(truthCsv, "sim-spirent-stuttgart-2023/truth-dynamic.csv");
  GSS_REQUIRE_DATASET(nav, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  const gnss::EphemerisStore store(gnss::readRinexNav(nav));
  const sim::CsvTrajectory truth(truthCsv);
  sim::DegraderSettings s;
  s.faults.lockLossPerSatPerS = 0.01;
  const std::string d = sim::test::scratchDir("degrade");
  sim::FaultLog log;
  sim::Degrader deg(store, truth, s);
  const sim::DegraderStats st = deg.run(rover, d + "/out.obs", log);
  EXPECT_EQ(st.epochsIn, 601u);
  EXPECT_GT(st.lockLosses, 30u);
  gnss::RinexObsReader a(rover), b(d + "/out.obs");
  gnss::ObservationEpoch ea, eb;
  std::size_t jumps = 0, flagged = 0, compared = 0;
  std::map<std::string, double> lastOffset;
  while (a.next(ea) && b.next(eb)) {
    ASSERT_EQ(ea.time, eb.time);
    for (const auto& sb : eb.satellites) {
      const auto* sa = ea.find(sb.sat);
      ASSERT_NE(sa, nullptr);
      for (auto* x = eb.begin(sb); x != eb.end(sb); ++x) {
        const auto* y = ea.find(*sa, x->code);
        ASSERT_NE(y, nullptr);
        if (gnss::hasValue(y->pseudorange_m)) {
          EXPECT_EQ(x->pseudorange_m, y->pseudorange_m);
        }
        if (!gnss::hasValue(y->carrierPhase_cyc)) continue;
        const double off = x->carrierPhase_cyc - y->carrierPhase_cyc;
        EXPECT_NEAR(off, std::round(off), 2e-3) << sb.sat.toString() << x->code.toString();
        const std::string key = sb.sat.toString() + x->code.toString();
        const auto it = lastOffset.find(key);
        if (it != lastOffset.end() && std::fabs(off - it->second) > 0.5) {
          ++jumps;
          if (x->lli & gnss::kLliSlip) ++flagged;
        }
        lastOffset[key] = off;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 5000u);
  EXPECT_GT(jumps, 20u);
  EXPECT_EQ(flagged, jumps);  // every new ambiguity is flagged
  EXPECT_LT(st.epochsOut, st.epochsIn + 1);
}

TEST(SimDegrader, CanyonsRemoveSatellites) {
  GSS_REQUIRE_DATASET(rover, "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(truthCsv, "sim-spirent-stuttgart-2023/truth-dynamic.csv");
  GSS_REQUIRE_DATASET(nav, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(gal, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  gnss::NavigationData n = gnss::readRinexNav(nav);
  gnss::readRinexNav(gal, n);
  const gnss::EphemerisStore store(n);
  const sim::CsvTrajectory truth(truthCsv);
  sim::DegraderSettings s;
  s.canyon.fraction = 1.0;
  s.maxSatsInCanyon = 7;
  sim::FaultLog log;
  sim::Degrader deg(store, truth, s);
  const sim::DegraderStats st = deg.run(rover, sim::test::scratchDir("canyon") + "/out.obs", log);
  EXPECT_GE(st.medianSatsIn, 18.0);
  EXPECT_LE(st.medianSatsOutCanyon, 7.0);
  EXPECT_GE(st.medianSatsOutCanyon, 3.0);
}
