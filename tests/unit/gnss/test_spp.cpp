// SPP estimator on synthetic satellites: pseudoranges generated from a known receiver, clocks and
// the same atmosphere models, then solved from the Earth's centre.
// The counting operator new/delete below pair malloc/free, which GCC cannot see through.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/spp.h"

using namespace gss::gnss;

// Counts heap allocations so that a test can check that a warmed-up solver allocates nothing.
static std::atomic<long> gAllocations{0};
void* operator new(std::size_t n) {
  ++gAllocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

const Eigen::Vector3d kRx(-3817692.0, 3562848.0, 3650171.0);  // near Nagoya
const GpsTime kTime = GpsTime::fromWeekTow(2320, 116400.0);

IonoParameters nagoyaIono() {
  IonoParameters p;
  p.hasGpsKlobuchar = true;
  p.gpsAlpha = {1.8626E-08, 2.2352E-08, -1.1921E-07, -5.9605E-08};
  p.gpsBeta = {1.2902E+05, 1.6384E+05, -1.9661E+05, -2.6214E+05};
  return p;
}

struct SatSpec {
  SatId sat;
  double azDeg, elDeg;
};

/** Satellite on a 26560 km sphere seen at az/el from kRx. */
Eigen::Vector3d satelliteAt(double azDeg, double elDeg) {
  const Geodetic g = ecefToGeodetic(kRx);
  const double az = azDeg * kDegToRad, el = elDeg * kDegToRad;
  const Eigen::Vector3d enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  const Eigen::Vector3d u = ecefToEnuRotation(g).transpose() * enu;
  const double R = 26560e3, b = kRx.dot(u);
  const double rho = -b + std::sqrt(b * b - kRx.squaredNorm() + R * R);
  return kRx + rho * u;
}

/** Builds measurements with per-system receiver clocks [m] (index = GnssSystem). */
std::vector<SppMeasurement> makeMeasurements(const std::vector<SatSpec>& specs, const std::array<double, kNumSystems>& clk,
                                             const BroadcastIonosphere& iono, double noise_m = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<SppMeasurement> out;
  const Geodetic g = ecefToGeodetic(kRx);
  for (const SatSpec& s : specs) {
    SppMeasurement m;
    m.sat = s.sat;
    m.band = s.sat.sys == GnssSystem::BeiDou ? '2' : '1';
    m.freq_Hz = carrierFrequency_Hz(s.sat.sys, m.band, 0);
    m.satPos_m = satelliteAt(s.azDeg, s.elDeg);
    m.satClock_s = 1e-4 * (s.sat.prn % 7 - 3);
    m.ephemerisVariance_m2 = 2.4 * 2.4;
    const AzEl ae = azimuthElevation(g, kRx, m.satPos_m);
    const double group = s.sat.sys == GnssSystem::QZSS ? clk[int(GnssSystem::GPS)] : clk[int(s.sat.sys)];
    m.pseudorange_m = geometricRangeSagnac_m(m.satPos_m, kRx) + group - kSpeedOfLight_mps * m.satClock_s +
                      iono.delay(s.sat.sys, m.freq_Hz, g, ae, kTime).delay_m + saastamoinenSlantDelay_m(g, ae.el_rad) +
                      noise_m * n01(rng);
    out.push_back(m);
  }
  return out;
}

std::vector<SatSpec> gpsConstellation() {
  return {{{GnssSystem::GPS, 5}, 50, 67},  {{GnssSystem::GPS, 11}, 158, 24}, {{GnssSystem::GPS, 13}, 8, 72},
          {{GnssSystem::GPS, 15}, 283, 57}, {{GnssSystem::GPS, 18}, 315, 29}, {{GnssSystem::GPS, 20}, 99, 50},
          {{GnssSystem::GPS, 24}, 199, 21}, {{GnssSystem::GPS, 29}, 251, 18}, {{GnssSystem::GPS, 30}, 50, 27}};
}

std::array<double, kNumSystems> clocks(double gps, double glo = 0, double gal = 0, double bds = 0) {
  std::array<double, kNumSystems> c{};
  c[int(GnssSystem::GPS)] = gps;
  c[int(GnssSystem::GLONASS)] = glo;
  c[int(GnssSystem::Galileo)] = gal;
  c[int(GnssSystem::BeiDou)] = bds;
  return c;
}

}  // namespace

TEST(Spp, RecoversPositionAndClockFromEarthCentre) {
  const BroadcastIonosphere iono(nagoyaIono());
  const auto meas = makeMeasurements(gpsConstellation(), clocks(266507.0), iono);
  SppSolver solver;
  const SppSolution& s = solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok) << toString(s.status);
  EXPECT_LT((s.position_m - kRx).norm(), 1e-3);
  EXPECT_NEAR(s.clockBias_m[int(GnssSystem::GPS)], 266507.0, 1e-3);
  EXPECT_TRUE(s.hasClock[int(GnssSystem::GPS)]);
  EXPECT_FALSE(s.hasClock[int(GnssSystem::Galileo)]);
  EXPECT_EQ(s.numSatellites, 9);
  EXPECT_EQ(s.degreesOfFreedom, 9 - 4);
  EXPECT_LT(s.chiSquare, 1e-6);
  EXPECT_GT(s.iterations, 2);
  // DOP identities and plausible values for a 9-satellite sky.
  EXPECT_NEAR(s.dops.pdop * s.dops.pdop, s.dops.hdop * s.dops.hdop + s.dops.vdop * s.dops.vdop, 1e-9);
  EXPECT_GT(s.dops.gdop, s.dops.pdop);
  EXPECT_GT(s.dops.pdop, 1.0);
  EXPECT_LT(s.dops.gdop, 5.0);
  // Per-satellite geometry: azimuth/elevation as constructed.
  for (std::size_t i = 0; i < meas.size(); ++i) {
    EXPECT_NEAR(s.satellites[i].az_rad * kRadToDeg, gpsConstellation()[i].azDeg, 1e-6);
    EXPECT_NEAR(s.satellites[i].el_rad * kRadToDeg, gpsConstellation()[i].elDeg, 1e-6);
    EXPECT_NEAR(s.satellites[i].residual_m, 0.0, 1e-3);
  }
  // Covariance: symmetric positive definite, metre level.
  EXPECT_LT((s.covariance_m2 - s.covariance_m2.transpose()).norm(), 1e-9);
  EXPECT_GT(s.covariance_m2.determinant(), 0.0);
  EXPECT_LT(std::sqrt(s.covariance_m2.trace()), 20.0);
}

TEST(Spp, OneClockPerSystemAndNoneForAbsentSystems) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto specs = gpsConstellation();
  specs.resize(5);
  specs.push_back({{GnssSystem::Galileo, 4}, 260, 50});
  specs.push_back({{GnssSystem::Galileo, 10}, 292, 62});
  specs.push_back({{GnssSystem::Galileo, 19}, 31, 60});
  specs.push_back({{GnssSystem::BeiDou, 1}, 166, 50});
  specs.push_back({{GnssSystem::BeiDou, 3}, 222, 42});
  specs.push_back({{GnssSystem::QZSS, 3}, 195, 54});
  const auto meas = makeMeasurements(specs, clocks(1000.0, 0.0, 1012.5, 995.0), iono);
  SppSolver solver;
  const SppSolution& s = solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok);
  EXPECT_LT((s.position_m - kRx).norm(), 1e-3);
  EXPECT_NEAR(s.clockBias_m[int(GnssSystem::GPS)], 1000.0, 1e-3);
  EXPECT_NEAR(s.clockBias_m[int(GnssSystem::Galileo)], 1012.5, 1e-3);
  EXPECT_NEAR(s.clockBias_m[int(GnssSystem::BeiDou)], 995.0, 1e-3);
  EXPECT_FALSE(s.hasClock[int(GnssSystem::GLONASS)]);
  EXPECT_TRUE(s.hasClock[int(GnssSystem::QZSS)]);  // shares GPS's
  EXPECT_EQ(s.numSatellites, 11);
  EXPECT_EQ(s.degreesOfFreedom, 11 - 3 - 3);
}

TEST(Spp, SeparateQzssClockWhenConfigured) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto specs = gpsConstellation();
  specs.push_back({{GnssSystem::QZSS, 3}, 195, 54});
  specs.push_back({{GnssSystem::QZSS, 7}, 197, 48});
  auto meas = makeMeasurements(specs, clocks(1000.0), iono);
  meas[9].pseudorange_m += 7.0;  // a QZSS-GPS bias
  meas[10].pseudorange_m += 7.0;
  SppOptions opt;
  opt.qzssSharesGpsClock = false;
  SppSolver solver(opt);
  const SppSolution& s = solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok);
  EXPECT_NEAR(s.clockBias_m[int(GnssSystem::QZSS)], 1007.0, 1e-3);
  EXPECT_LT((s.position_m - kRx).norm(), 1e-3);
}

TEST(Spp, ElevationMaskDropsLowSatellites) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto specs = gpsConstellation();
  specs.push_back({{GnssSystem::GPS, 2}, 120, 10});
  const auto meas = makeMeasurements(specs, clocks(0.0), iono);
  SppSolver solver;  // 15 deg default
  const SppSolution& s = solver.solve(kTime, meas, iono, kRx + Eigen::Vector3d(100, -50, 30));
  ASSERT_EQ(s.status, SppStatus::Ok);
  EXPECT_EQ(s.numSatellites, 9);
  EXPECT_FALSE(s.satellites.back().used);
  EXPECT_NEAR(s.satellites.back().el_rad * kRadToDeg, 10.0, 1e-6);
  SppOptions low;
  low.elevationMask_rad = 5.0 * kDegToRad;
  SppSolver lowSolver(low);
  EXPECT_EQ(lowSolver.solve(kTime, meas, iono, Eigen::Vector3d::Zero()).numSatellites, 10);
}

TEST(Spp, WeightsFollowTheErrorModel) {
  const BroadcastIonosphere iono(nagoyaIono());
  const auto meas = makeMeasurements(gpsConstellation(), clocks(0.0), iono);
  SppSolver solver;
  const SppSolution& s = solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok);
  const Geodetic g = ecefToGeodetic(kRx);
  for (std::size_t i = 0; i < meas.size(); ++i) {
    const double el = s.satellites[i].el_rad;
    const AzEl ae{s.satellites[i].az_rad, el};
    const double ion = iono.delay(GnssSystem::GPS, kFreqL1_Hz, g, ae, kTime).delay_m;
    // a^2 + b^2/sin(el) + URA^2 + code bias^2 + (0.5 iono)^2 + (0.3/(sin el + 0.1))^2
    const double var = 0.09 + 0.09 / std::sin(el) + 2.4 * 2.4 + 0.09 + 0.25 * ion * ion +
                       std::pow(0.3 / (std::sin(el) + 0.1), 2);
    EXPECT_NEAR(s.satellites[i].sigma_m, std::sqrt(var), 1e-6);
  }
}

TEST(Spp, GlonassWeightFactorAndSinSquaredOption) {
  const BroadcastIonosphere noIono{IonoParameters{}};
  std::vector<SatSpec> specs = gpsConstellation();
  specs.push_back({{GnssSystem::GLONASS, 1}, 45, 34});
  specs.push_back({{GnssSystem::GLONASS, 17}, 267, 54});
  const auto meas = makeMeasurements(specs, clocks(0.0, 3.0), noIono);
  SppOptions opt;
  opt.elevationWeightPower = 2;
  opt.useIonosphere = false;
  SppSolver solver(opt);
  const SppSolution& s = solver.solve(kTime, meas, noIono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok);
  const double el = s.satellites[9].el_rad, se = std::sin(el);
  const double var = 1.5 * 1.5 * (0.09 + 0.09 / (se * se)) + 2.4 * 2.4 + 0.09 + 25.0 + std::pow(0.3 / (se + 0.1), 2);
  EXPECT_NEAR(s.satellites[9].sigma_m, std::sqrt(var), 1e-6);
  EXPECT_NEAR(s.clockBias_m[int(GnssSystem::GLONASS)], 3.0, 1e-3);
}

TEST(Spp, TooFewSatellites) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto specs = gpsConstellation();
  specs.resize(3);
  SppOptions acceptUnverified;  // RTKLIB's behaviour: a solution without redundancy is accepted
  acceptUnverified.minRedundancy = 0;
  SppSolver solver(acceptUnverified);
  EXPECT_EQ(solver.solve(kTime, makeMeasurements(specs, clocks(0), iono), iono, Eigen::Vector3d::Zero()).status,
            SppStatus::TooFewSatellites);
  // Four GPS and one Galileo: 5 unknowns, 5 measurements -> still solvable, no redundancy.
  const auto all = gpsConstellation();
  specs = {all[1], all[4], all[5], all[7], {{GnssSystem::Galileo, 4}, 260, 50}};  // a good-GDOP subset
  const SppSolution& s = solver.solve(kTime, makeMeasurements(specs, clocks(0, 0, 10), iono), iono, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.status, SppStatus::Ok) << toString(s.status) << " gdop " << s.dops.gdop << " it " << s.iterations;
  EXPECT_EQ(s.degreesOfFreedom, 0);
  // By default such a solution is refused (a blunder in it could not be seen), with a reason.
  SppSolver strict;
  const auto meas = makeMeasurements(specs, clocks(0, 0, 10), iono);
  EXPECT_EQ(strict.solve(kTime, meas, iono, Eigen::Vector3d::Zero()).status, SppStatus::NoRedundancy);
  // One more satellite gives one redundant measurement: accepted.
  specs.push_back(all[2]);
  EXPECT_EQ(strict.solve(kTime, makeMeasurements(specs, clocks(0, 0, 10), iono), iono, Eigen::Vector3d::Zero()).status,
            SppStatus::Ok);
  specs.pop_back();
  // Three GPS and one Galileo: the Galileo satellite only fixes its own clock.
  specs.erase(specs.begin());
  EXPECT_EQ(solver.solve(kTime, makeMeasurements(specs, clocks(0, 0, 10), iono), iono, Eigen::Vector3d::Zero()).status,
            SppStatus::TooFewSatellites);
}

TEST(Spp, SingularGeometry) {
  // All satellites in one vertical plane (same azimuth or opposite): the cross-plane coordinate is unobservable.
  const BroadcastIonosphere iono(nagoyaIono());
  const std::vector<SatSpec> specs = {{{GnssSystem::GPS, 1}, 40, 20}, {{GnssSystem::GPS, 2}, 40, 40},
                                      {{GnssSystem::GPS, 3}, 40, 60}, {{GnssSystem::GPS, 4}, 220, 30},
                                      {{GnssSystem::GPS, 6}, 220, 70}, {{GnssSystem::GPS, 7}, 40, 85}};
  SppSolver solver;
  const SppSolution& s = solver.solve(kTime, makeMeasurements(specs, clocks(0), iono), iono, kRx);
  EXPECT_EQ(s.status, SppStatus::SingularGeometry) << toString(s.status);
}

TEST(Spp, RaimExcludesAFaultySatellite) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto meas = makeMeasurements(gpsConstellation(), clocks(100.0), iono, 0.5, 7);
  meas[3].pseudorange_m += 60.0;  // G15 faulty
  SppOptions noRaim;
  noRaim.maxExclusions = 0;
  SppSolver plain(noRaim);
  EXPECT_EQ(plain.solve(kTime, meas, iono, Eigen::Vector3d::Zero()).status, SppStatus::FailedResidualTest);
  SppSolver solver;
  const SppSolution& s = solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok);
  ASSERT_EQ(s.excludedSatellites.size(), 1u);
  EXPECT_EQ(s.excludedSatellites[0], (SatId{GnssSystem::GPS, 15}));
  EXPECT_TRUE(s.satellites[3].excluded);
  EXPECT_FALSE(s.satellites[3].used);
  EXPECT_EQ(s.numSatellites, 8);
  EXPECT_LT((s.position_m - kRx).norm(), 5.0);
}

TEST(Spp, RaimExcludesTwoFaultySatellites) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto specs = gpsConstellation();
  specs.push_back({{GnssSystem::GPS, 2}, 130, 40});
  specs.push_back({{GnssSystem::GPS, 7}, 350, 35});
  auto meas = makeMeasurements(specs, clocks(100.0), iono, 0.3, 3);
  meas[1].pseudorange_m += 80.0;
  meas[6].pseudorange_m -= 120.0;
  SppSolver solver;
  const SppSolution& s = solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  ASSERT_EQ(s.status, SppStatus::Ok) << toString(s.status);
  ASSERT_EQ(s.excludedSatellites.size(), 2u);
  EXPECT_TRUE(s.satellites[1].excluded);
  EXPECT_TRUE(s.satellites[6].excluded);
  EXPECT_LT((s.position_m - kRx).norm(), 5.0);
}

TEST(Spp, NotConvergedWhenIterationsAreTooFew) {
  const BroadcastIonosphere iono(nagoyaIono());
  SppOptions opt;
  opt.maxIterations = 2;
  SppSolver solver(opt);
  EXPECT_EQ(solver.solve(kTime, makeMeasurements(gpsConstellation(), clocks(0), iono), iono, Eigen::Vector3d::Zero()).status,
            SppStatus::NotConverged);
}

TEST(Spp, WarmSolverDoesNotAllocate) {
  const BroadcastIonosphere iono(nagoyaIono());
  auto meas = makeMeasurements(gpsConstellation(), clocks(100.0), iono, 0.5, 7);
  meas[3].pseudorange_m += 60.0;  // exercise the exclusion path too
  SppSolver solver;
  solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  const long before = gAllocations.load();
  for (int i = 0; i < 10; ++i) solver.solve(kTime, meas, iono, Eigen::Vector3d::Zero());
  EXPECT_EQ(gAllocations.load() - before, 0);
}

TEST(SppHelpers, ChiSquareQuantiles) {
  // Published 99.9 % points of the chi-square distribution.
  EXPECT_NEAR(chiSquareQuantile(0.999, 1), 10.828, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.999, 5), 20.515, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.999, 10), 29.588, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.999, 30), 59.703, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.95, 2), 5.991, 1e-3);
}

TEST(SppHelpers, EphemerisVariance) {
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::GPS, 2.0), 2.4 * 2.4);
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::GPS, 2.4), 2.4 * 2.4);
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::QZSS, 2.8), 3.4 * 3.4);
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::BeiDou, 0.0), 2.4 * 2.4);
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::Galileo, 3.12), 3.12 * 3.12);
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::Galileo, -1.0), 500.0 * 500.0);
  EXPECT_DOUBLE_EQ(ephemerisVariance_m2(GnssSystem::GLONASS, 0.0), 25.0);
}

TEST(SppHelpers, SignalSelectionFollowsPriority) {
  ObservationEpoch e;
  auto addSat = [&](SatId sat, std::initializer_list<std::pair<SignalCode, double>> sigs) {
    SatelliteObservation so;
    so.sat = sat;
    so.firstSignal = uint16_t(e.signals.size());
    for (const auto& [code, pr] : sigs) {
      SignalObservation s;
      s.code = code;
      s.pseudorange_m = pr;
      e.signals.push_back(s);
    }
    so.numSignals = uint16_t(e.signals.size() - so.firstSignal);
    e.satellites.push_back(so);
  };
  addSat({GnssSystem::GPS, 1}, {{{'1', 'W'}, 2.0e7 + 1}, {{'1', 'C'}, 2.0e7}, {{'2', 'W'}, 2.0e7 + 2}});
  addSat({GnssSystem::GPS, 2}, {{{'1', 'W'}, 2.1e7}, {{'1', 'C'}, kNoValue}});
  addSat({GnssSystem::GLONASS, 3}, {{{'1', 'C'}, 2.2e7}, {{'1', 'P'}, 2.2e7 + 1}});
  addSat({GnssSystem::BeiDou, 4}, {{{'7', 'I'}, 2.3e7}, {{'2', 'I'}, 2.3e7 + 1}});
  addSat({GnssSystem::Galileo, 5}, {{{'5', 'Q'}, 2.4e7}});
  EXPECT_EQ(selectSppSignal(e, e.satellites[0])->code, (SignalCode{'1', 'C'}));
  EXPECT_EQ(selectSppSignal(e, e.satellites[1])->code, (SignalCode{'1', 'W'}));
  EXPECT_EQ(selectSppSignal(e, e.satellites[2])->code, (SignalCode{'1', 'P'}));
  EXPECT_EQ(selectSppSignal(e, e.satellites[3])->code, (SignalCode{'2', 'I'}));
  EXPECT_EQ(selectSppSignal(e, e.satellites[4]), nullptr);
}

// ---- with real files: the full path (code selection, ephemerides, group delays) ----------------
#include <fstream>

#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "test_paths.h"

TEST(SppRealData, NagoyaRoverNearTruthWithoutPerEpochAllocation) {
  GSS_REQUIRE_DATASET(obsPath, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(navPath, "static-1m-nagoya-2024/base.nav");
  GSS_REQUIRE_DATASET(truthPath, "static-1m-nagoya-2024/truth.xyz");
  Eigen::Vector3d truth;
  std::ifstream(truthPath) >> truth.x() >> truth.y() >> truth.z();
  const EphemerisStore store(readRinexNav(navPath));
  RinexObsReader reader(obsPath);
  std::vector<ObservationEpoch> epochs;
  ObservationEpoch e;
  while (epochs.size() < 60 && reader.next(e)) epochs.push_back(e);
  ASSERT_EQ(epochs.size(), 60u);

  SppSolver solver;
  Eigen::Vector3d guess = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) guess = solver.solve(epochs[std::size_t(i)], store, guess).position_m;  // warm-up
  const long before = gAllocations.load();
  int ok = 0;
  double worstHorizontal = 0;
  const Eigen::Matrix3d R = ecefToEnuRotation(ecefToGeodetic(truth));
  for (const ObservationEpoch& ep : epochs) {
    const SppSolution& s = solver.solve(ep, store, guess);
    if (!s.ok()) continue;
    ++ok;
    guess = s.position_m;
    worstHorizontal = std::max(worstHorizontal, (R * (s.position_m - truth)).head<2>().norm());
    EXPECT_GE(s.numSatellites, 30);  // GPS+GLONASS+Galileo+BeiDou+QZSS all used
    EXPECT_TRUE(s.hasClock[int(GnssSystem::GLONASS)] && s.hasClock[int(GnssSystem::BeiDou)] &&
                s.hasClock[int(GnssSystem::Galileo)]);
  }
  EXPECT_EQ(gAllocations.load() - before, 0) << "per-epoch heap allocations";
  EXPECT_EQ(ok, 60);
  EXPECT_LT(worstHorizontal, 5.0);
}
