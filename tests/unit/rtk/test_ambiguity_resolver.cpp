// DD ambiguity formation (hand example) and integer AR with partial AR on a synthetic float state.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "gss/rtk/ambiguity_resolver.h"

namespace gss::rtk {
namespace {

using gnss::GnssSystem;
using gnss::SatId;

TEST(AmbiguityResolver, FormsDdAgainstHighestSatellitePerSystemAndSlot) {
  // G05 (60 deg), G12 (40), G20 (70) on slot 0; G05, G20 on slot 1; E11 (50), E30 (30) on slot 0.
  const std::vector<ArCandidate> c = {
      {SatId(GnssSystem::GPS, 5), 0, 3, 60, 1},  {SatId(GnssSystem::GPS, 12), 0, 4, 40, 2},
      {SatId(GnssSystem::GPS, 20), 0, 5, 70, 3}, {SatId(GnssSystem::GPS, 5), 1, 6, 60, 4},
      {SatId(GnssSystem::GPS, 20), 1, 7, 70, 5}, {SatId(GnssSystem::Galileo, 11), 0, 8, 50, 6},
      {SatId(GnssSystem::Galileo, 30), 0, 9, 30, 7}};
  std::vector<DdAmbiguity> dd;
  AmbiguityResolver::formAmbiguities(c, {}, dd);
  // Expected pairs (sat index, ref index): G05-G20, G12-G20 (slot 0), G05-G20 (slot 1), E30-E11.
  ASSERT_EQ(dd.size(), 4u);
  EXPECT_EQ(dd[0].sat, 0);
  EXPECT_EQ(dd[0].ref, 2);
  EXPECT_EQ(dd[1].sat, 1);
  EXPECT_EQ(dd[1].ref, 2);
  EXPECT_EQ(dd[2].sat, 3);
  EXPECT_EQ(dd[2].ref, 4);
  EXPECT_EQ(dd[3].sat, 6);
  EXPECT_EQ(dd[3].ref, 5);
  // Excluding G20 makes G05 the GPS reference.
  AmbiguityResolver::formAmbiguities(c, {SatId(GnssSystem::GPS, 20)}, dd);
  ASSERT_EQ(dd.size(), 2u);
  EXPECT_EQ(dd[0].sat, 1);
  EXPECT_EQ(dd[0].ref, 0);
  EXPECT_EQ(dd[1].sat, 6);
}

/** A state [pos(3), SD biases(k)] with biases near chosen integers and a diagonal covariance. */
struct FloatState {
  Eigen::VectorXd x;
  Eigen::MatrixXd P;
  std::vector<ArCandidate> cands;
};

FloatState makeState(const std::vector<double>& offsets_cyc, double sigma_cyc) {
  const int k = int(offsets_cyc.size());
  FloatState s;
  s.x = Eigen::VectorXd::Zero(3 + k);
  s.P = Eigen::MatrixXd::Zero(3 + k, 3 + k);
  s.x.head<3>() = Eigen::Vector3d(10, 20, 30);
  s.P.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * 0.04;
  for (int i = 0; i < k; ++i) {
    const int idx = 3 + i;
    s.x[idx] = 100.0 * (i + 1) + offsets_cyc[std::size_t(i)];
    s.P(idx, idx) = sigma_cyc * sigma_cyc;
    // Position-bias correlations differing per bias (so that DDs correlate with the position).
    s.P(0, idx) = s.P(idx, 0) = 0.002 * (i + 1) * sigma_cyc * sigma_cyc;
    s.cands.push_back({SatId(GnssSystem::GPS, i + 1), 0, idx, 80.0 - 8.0 * i, uint32_t(i + 1)});
  }
  return s;
}

/** The mechanism on small sets: 4 ambiguities and any number of satellites suffice. */
RtkOptions smallSetOptions() {
  RtkOptions o;
  o.minAmbiguities = 4;
  o.arMinDdSatellites = 0;
  return o;
}

TEST(AmbiguityResolver, FixesCleanFloatsAndConditionsPosition) {
  RtkOptions o = smallSetOptions();
  FloatState s = makeState({0.02, -0.03, 0.01, 0.04, -0.02, 0.03}, 0.05);
  AmbiguityResolver ar(o);
  const ArResult& r = ar.resolve(s.cands, s.x, s.P);
  ASSERT_TRUE(r.fixed);
  EXPECT_GE(r.ratio, 3.0);
  ASSERT_EQ(r.ambiguities.size(), 5u);
  for (int j = 0; j < 5; ++j) EXPECT_EQ(r.integers[j], 100.0 * (r.ambiguities[std::size_t(j)].sat + 1) - 100.0);
  // Fixed position: x - P_xa Q_a^-1 (a - a_int) computed by hand for this structure.
  Eigen::VectorXd a(5), ai(5);
  Eigen::MatrixXd Q(5, 5), Pxa(3, 5);
  for (int j = 0; j < 5; ++j) {
    const int sj = s.cands[std::size_t(r.ambiguities[std::size_t(j)].sat)].stateIndex, rj = 3;
    a[j] = s.x[sj] - s.x[rj];
    ai[j] = std::round(a[j]);
    for (int k = 0; k < 5; ++k) {
      const int sk = s.cands[std::size_t(r.ambiguities[std::size_t(k)].sat)].stateIndex;
      Q(j, k) = s.P(sj, sk) - s.P(sj, rj) - s.P(rj, sk) + s.P(rj, rj);
    }
    Pxa.col(j) = s.P.block(0, sj, 3, 1) - s.P.block(0, rj, 3, 1);
  }
  const Eigen::Vector3d expected = s.x.head<3>() - Pxa * Q.ldlt().solve(a - ai);
  EXPECT_LT((r.position_m - expected).norm(), 1e-9);
  EXPECT_LT(r.covariance_m2(0, 0), s.P(0, 0));
}

TEST(AmbiguityResolver, PartialArDropsTheLowSatelliteThatSpoilsValidation) {
  RtkOptions o = smallSetOptions();
  // The lowest satellite (last) sits half-way between two integers: the full set fails the ratio.
  FloatState s = makeState({0.02, -0.03, 0.01, 0.04, -0.02, 0.03, 0.48}, 0.05);
  o.partialAr = false;
  AmbiguityResolver full(o);
  EXPECT_FALSE(full.resolve(s.cands, s.x, s.P).fixed);
  o.partialAr = true;
  AmbiguityResolver partial(o);
  const ArResult& r = partial.resolve(s.cands, s.x, s.P);
  ASSERT_TRUE(r.fixed);
  EXPECT_EQ(r.ambiguities.size(), 5u);
  for (const DdAmbiguity& d : r.ambiguities) EXPECT_NE(d.sat, 6);  // G07 (lowest) excluded
  EXPECT_EQ(r.attempts, 2);
  EXPECT_EQ(r.excludedSatellites, 1);
  EXPECT_GE(r.successRate, o.minSuccessRate);
  // With a minimum of 6 ambiguities the 5 left after dropping G07 are not enough: no fix.
  o.minAmbiguities = 6;
  AmbiguityResolver strict(o);
  EXPECT_FALSE(strict.resolve(s.cands, s.x, s.P).fixed);
}

TEST(AmbiguityResolver, LowSuccessRateRejectsUnlessRatioIsOverwhelming) {
  RtkOptions o = smallSetOptions();
  // Wide floats (0.3 cycles) close to integers: the ratio passes but the success rate is low.
  FloatState s = makeState({0.01, -0.01, 0.02, 0.0, -0.02, 0.01}, 0.3);
  o.ratioOverridingSuccessRate = 1e9;
  o.partialAr = false;
  AmbiguityResolver ar(o);
  const ArResult& r = ar.resolve(s.cands, s.x, s.P);
  EXPECT_LT(r.successRate, 0.999);
  EXPECT_GE(r.ratio, o.ratioThreshold);
  EXPECT_FALSE(r.fixed);
  o.ratioOverridingSuccessRate = r.ratio;  // an overwhelming ratio accepts the fix anyway
  AmbiguityResolver overridden(o);
  EXPECT_TRUE(overridden.resolve(s.cands, s.x, s.P).fixed);
  o.ratioOverridingSuccessRate = 1e9;
  o.minSuccessRate = 0;
  AmbiguityResolver noSr(o);
  EXPECT_TRUE(noSr.resolve(s.cands, s.x, s.P).fixed);
}

/** Rejects every set that fixes `bad` and checks the fixed-state increment it is handed. */
class RejectsOneSatellite : public FixValidator {
 public:
  RejectsOneSatellite(const FloatState& s, SatId bad) : s_(s), bad_(bad) {}
  bool acceptFix(const Eigen::Ref<const Eigen::VectorXd>& dx, SatId& offender) override {
    ++calls;
    // x + dx is the float state conditioned on the integers: its DD of every fixed pair is whole.
    const Eigen::VectorXd xf = s_.x + dx;
    int fixedDds = 0;
    for (const ArCandidate& c : s_.cands)
      if (!(c.sat == refSat) && std::fabs(xf[c.stateIndex] - xf[3] - std::round(xf[c.stateIndex] - xf[3])) < 1e-9)
        ++fixedDds;
    wholeDds = fixedDds;
    for (const ArCandidate& c : s_.cands)
      if (c.sat == bad_ && std::fabs(dx[c.stateIndex]) > 1e-12) {  // the bad bias moved: it was fixed
        offender = bad_;
        return false;
      }
    return true;
  }
  SatId refSat = SatId(GnssSystem::GPS, 1);  ///< the highest candidate of makeState
  int calls = 0, wholeDds = 0;

 private:
  const FloatState& s_;
  SatId bad_;
};

TEST(AmbiguityResolver, SetTheValidatorRejectsIsRetriedWithoutTheSatelliteItNames) {
  RtkOptions o = smallSetOptions();
  FloatState s = makeState({0.02, -0.03, 0.01, 0.04, -0.02, 0.03, 0.01}, 0.05);
  const SatId g03(GnssSystem::GPS, 3);  // mid elevation: elevation-order exclusion would drop G07 first
  RejectsOneSatellite v(s, g03);
  AmbiguityResolver ar(o);
  const ArResult& r = ar.resolve(s.cands, s.x, s.P, &v);
  ASSERT_TRUE(r.fixed);
  EXPECT_EQ(v.calls, 2);
  EXPECT_EQ(r.attempts, 2);
  EXPECT_EQ(r.residualExclusions, 1);
  EXPECT_EQ(r.excludedSatellites, 1);
  ASSERT_EQ(r.ambiguities.size(), 5u);
  for (const DdAmbiguity& d : r.ambiguities) EXPECT_FALSE(s.cands[std::size_t(d.sat)].sat == g03);
  EXPECT_EQ(v.wholeDds, 5);  // the accepted increment makes exactly the 5 fixed DDs whole
  // Without the validator the full set is accepted at once.
  AmbiguityResolver plain(o);
  EXPECT_EQ(plain.resolve(s.cands, s.x, s.P).ambiguities.size(), 6u);
  // Without partial AR a rejected set is no fix.
  o.partialAr = false;
  AmbiguityResolver strict(o);
  RejectsOneSatellite v2(s, g03);
  EXPECT_FALSE(strict.resolve(s.cands, s.x, s.P, &v2).fixed);
  EXPECT_EQ(v2.calls, 1);
}

TEST(AmbiguityResolver, SmallSetWithAYoungArcIsNoFix) {
  RtkOptions o = smallSetOptions();
  FloatState s = makeState({0.02, -0.03, 0.01, 0.04, -0.02, 0.03}, 0.05);  // 5 DD satellites
  s.cands[3].young = true;  // G04 restarted a moment ago while the filter ran
  o.arMinDdSatellites = 5;  // 5 is not small: the young arc takes part
  EXPECT_TRUE(AmbiguityResolver(o).resolve(s.cands, s.x, s.P).fixed);
  o.arMinDdSatellites = 6;  // small: no set with G04 is fixed; partial AR finds none without it
  o.partialAr = false;
  EXPECT_FALSE(AmbiguityResolver(o).resolve(s.cands, s.x, s.P).fixed);
  s.cands[3].young = false;
  EXPECT_TRUE(AmbiguityResolver(o).resolve(s.cands, s.x, s.P).fixed);
  s.cands[0].young = true;  // a young reference counts too
  EXPECT_FALSE(AmbiguityResolver(o).resolve(s.cands, s.x, s.P).fixed);
}

TEST(AmbiguityResolver, TooFewAmbiguitiesIsNoFix) {
  RtkOptions o = smallSetOptions();
  FloatState s = makeState({0.0, 0.0, 0.0}, 0.01);
  AmbiguityResolver ar(o);
  EXPECT_FALSE(ar.resolve(s.cands, s.x, s.P).fixed);
}

}  // namespace
}  // namespace gss::rtk
