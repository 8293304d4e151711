// Every edge's analytic Jacobian against central numerical differentiation of its residual.
#include <gss/graph/edges.h>
#include <gss/graph/graph.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "numeric_jacobian.h"

using namespace gss::graph;
using gss::graph::test_support::expectJacobiansMatch;

namespace {

struct Scene {
  Eigen::Vector3d base_m{-3961904.9, 3348993.8, 3698211.7};
  Eigen::Vector3d rover_m = base_m + Eigen::Vector3d(812.3, -431.0, 290.4);
  SatelliteGeometry sat(double x, double y, double z) const {
    SatelliteGeometry g;
    g.atRover_m = Eigen::Vector3d(x, y, z);
    g.atBase_m = g.atRover_m + Eigen::Vector3d(1.7, -2.1, 0.4);  // different emission times
    return g;
  }
};

/** The vertices of a phase group test: the rover position, N_ref = 10 and N_k = -3, 44 (, 7.5). */
struct GroupVertices {
  PositionVertex* x;
  AmbiguityVertex* nRef;
  std::vector<AmbiguityVertex*> others;
  GroupVertices(Graph& g, const Scene& s, std::vector<double> othersCycles = {-3.0, 44.0})
      : x(g.addVertex<PositionVertex>(s.rover_m)), nRef(g.addVertex<AmbiguityVertex>(10.0)) {
    for (double n : othersCycles) others.push_back(g.addVertex<AmbiguityVertex>(n));
  }
};

}  // namespace

TEST(GraphEdges, GeometricRangeGradientIncludesSagnac) {
  const Eigen::Vector3d sat(-12e6, 21e6, 9e6), rx(-3961904.9, 3348993.8, 3698211.7);
  const Eigen::RowVector3d g = geometricRangeGradient(sat, rx);
  const Eigen::RowVector3d noSagnac = -(sat - rx).normalized().transpose();
  EXPECT_GT((g - noSagnac).norm(), 1e-6);  // omega/c * |(-s_y, s_x)| ~ 6e-6
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d p = rx, m = rx;
    p(c) += 10.0;  // rounding of a 2.6e7 m range: ~3e-9 m / 20 m
    m(c) -= 10.0;
    EXPECT_NEAR(g(c), (geometricRange_m(sat, p) - geometricRange_m(sat, m)) / 20.0, 1e-9);
  }
}

TEST(GraphEdges, PositionPriorAndDifference) {
  Graph g;
  auto* x = g.addVertex<PositionVertex>(Eigen::Vector3d(1.0, -2.0, 3.0));
  auto* y = g.addVertex<PositionVertex>(Eigen::Vector3d(4.0, 0.5, -1.0));
  expectJacobiansMatch(PositionPriorEdge(x, Eigen::Vector3d(0.1, 0.2, 0.3), NoiseModel::isotropic(3, 0.1)), 0.5, 1e-9);
  expectJacobiansMatch(PositionDifferenceEdge(x, y, Eigen::Vector3d(3, 2, 1), NoiseModel::isotropic(3, 0.1)), 0.5, 1e-9);
  auto* n = g.addVertex<AmbiguityVertex>(12.3);
  expectJacobiansMatch(AmbiguityPriorEdge(n, 12.0, 0.1), 0.5, 1e-9);
  auto* m = g.addVertex<AmbiguityVertex>(-4.7);
  const AmbiguityCombinationEdge d({n, m}, {1.0, -1.0}, 17.0, 1e-4);
  expectJacobiansMatch(d, 0.5, 1e-9);
  Eigen::VectorXd r(1);
  d.evaluateError(r, nullptr);
  EXPECT_NEAR(r(0), 12.3 - (-4.7) - 17.0, 1e-12);
  auto* l = g.addVertex<AmbiguityVertex>(2.25);
  const AmbiguityCombinationEdge c({n, m, l}, {2.0, -1.0, 3.0}, 5.0, 1e-3);
  expectJacobiansMatch(c, 0.5, 1e-9);
  c.evaluateError(r, nullptr);
  EXPECT_NEAR(r(0), 2 * 12.3 + 4.7 + 3 * 2.25 - 5.0, 1e-12);
  EXPECT_THROW(AmbiguityCombinationEdge({n, m}, {1.0}, 0.0, 1e-3), std::invalid_argument);
}

TEST(GraphEdges, DoubleDifferencePhaseAndCode) {
  Scene s;
  Graph g;
  auto* x = g.addVertex<PositionVertex>(s.rover_m);
  auto* ni = g.addVertex<AmbiguityVertex>(103.0);
  auto* nj = g.addVertex<AmbiguityVertex>(-57.0);
  const DoubleDifferenceRange dd(s.sat(-12e6, 21e6, 9e6), s.sat(-20e6, 5e6, 16e6), s.base_m);
  DoubleDifferencePhaseEdge phase(x, ni, nj, dd, 0.19, 1234.5, 0.01, 0.003);
  expectJacobiansMatch(phase, 0.5, 1e-8);
  // Residual by hand: lambda (Ni - Nj) + DD range + corrections - measurement.
  Eigen::VectorXd r(1);
  phase.evaluateError(r, nullptr);
  const double ddRange = (geometricRange_m(s.sat(-12e6, 21e6, 9e6).atRover_m, s.rover_m) -
                          geometricRange_m(s.sat(-12e6, 21e6, 9e6).atBase_m, s.base_m)) -
                         (geometricRange_m(s.sat(-20e6, 5e6, 16e6).atRover_m, s.rover_m) -
                          geometricRange_m(s.sat(-20e6, 5e6, 16e6).atBase_m, s.base_m));
  EXPECT_NEAR(r(0), 0.19 * 160.0 + ddRange + 0.01 - 1234.5, 1e-7);
  expectJacobiansMatch(DoubleDifferenceCodeEdge(x, dd, 321.0, -0.2, 0.3), 0.5, 1e-8);
}

TEST(GraphEdges, DoubleDifferencePhaseGroup) {
  Scene s;
  Graph g;
  auto [x, nRef, others] = GroupVertices(g, s, {-3.0, 44.0, 7.5});
  const SatelliteGeometry ref = s.sat(-12e6, 21e6, 9e6);
  std::vector<DoubleDifferenceRange> ranges{{ref, s.sat(-20e6, 5e6, 16e6), s.base_m},
                                            {ref, s.sat(-2e6, 15e6, 21e6), s.base_m},
                                            {ref, s.sat(-16e6, 18e6, -4e6), s.base_m}};
  const Eigen::VectorXd cov_sigmas = (Eigen::VectorXd(4) << 0.003, 0.004, 0.005, 0.008).finished();
  DoubleDifferencePhaseGroupEdge e(x, nRef, others, ranges, 0.19, Eigen::Vector3d(10, 20, 30), Eigen::Vector3d::Zero(),
                                   doubleDifferenceCovariance(cov_sigmas));
  expectJacobiansMatch(e, 0.5, 1e-8);
  // The DD covariance: diag(s_k^2) + s_ref^2 11^T.
  const Eigen::MatrixXd cov = doubleDifferenceCovariance(cov_sigmas);
  EXPECT_DOUBLE_EQ(cov(0, 0), 0.003 * 0.003 + 0.004 * 0.004);
  EXPECT_DOUBLE_EQ(cov(0, 2), 0.003 * 0.003);
  // Whitening is exact: R^T R = Sigma^-1.
  EXPECT_LT((e.noise().information() * cov - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-9);
}

TEST(GraphEdges, DoubleDifferencePhaseGroupWithPerSatelliteWavelengths) {
  // GLONASS FDMA G1: 1602 + 0.5625 k MHz, a different wavelength per satellite (channels 1, -7, 6, 0).
  auto g1 = [](int k) { return 299792458.0 / (1602e6 + 0.5625e6 * k); };
  Scene s;
  Graph g;
  auto* x = g.addVertex<PositionVertex>(s.rover_m);
  auto* nRef = g.addVertex<AmbiguityVertex>(1.2e6 + 0.3);  // SD values of real size: the products must not cancel badly
  std::vector<AmbiguityVertex*> others{g.addVertex<AmbiguityVertex>(-3.0e5), g.addVertex<AmbiguityVertex>(4.4e6),
                                       g.addVertex<AmbiguityVertex>(7.5)};
  const SatelliteGeometry ref = s.sat(-12e6, 21e6, 9e6);
  const std::vector<DoubleDifferenceRange> ranges{{ref, s.sat(-20e6, 5e6, 16e6), s.base_m},
                                                  {ref, s.sat(-2e6, 15e6, 21e6), s.base_m},
                                                  {ref, s.sat(-16e6, 18e6, -4e6), s.base_m}};
  const std::vector<double> lambdas{g1(-7), g1(6), g1(0)};
  const Eigen::Vector3d dd(10, 20, 30), corr(0.01, -0.02, 0.03);
  const NoiseModel noise = NoiseModel::doubleDifference(Eigen::Vector4d(0.003, 0.004, 0.005, 0.008));
  DoubleDifferenceGroupEdge e(x, nRef, others, ranges, g1(1), lambdas, dd, corr, noise);
  expectJacobiansMatch(e, 0.5, 1e-8);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(e.otherWavelength_m(k), lambdas[std::size_t(k)]);
  // r_k = lambda_ref N_ref - lambda_k N_k + DD range + corrections - measurement.
  Eigen::VectorXd r(3);
  e.evaluateError(r, nullptr);
  for (int k = 0; k < 3; ++k) {
    const std::size_t i = std::size_t(k);
    const double expected = g1(1) * nRef->cycles() - lambdas[i] * others[i]->cycles() + ranges[i].value_m(s.rover_m) +
                            corr(k) - dd(k);
    EXPECT_NEAR(r(k), expected, 1e-8) << k;
  }
  // The common shift of the SD ambiguities (the gauge) is seen, weakly: r_k moves by (lambda_ref - lambda_k) c.
  const double c = 1000.0;
  nRef->setValue(AmbiguityVertex::Value::Constant(nRef->cycles() + c));
  for (AmbiguityVertex* n : others) n->setValue(AmbiguityVertex::Value::Constant(n->cycles() + c));
  Eigen::VectorXd shifted(3);
  e.evaluateError(shifted, nullptr);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(shifted(k) - r(k), (g1(1) - lambdas[std::size_t(k)]) * c, 1e-7) << k;
    EXPECT_GT(std::fabs(shifted(k) - r(k)), 1e-3) << k;  // ~1e-4 m per cycle and channel
  }
  // Equal wavelengths: nothing stored, and the same bits as the single-wavelength edge.
  DoubleDifferenceGroupEdge same(x, nRef, others, ranges, 0.19, std::vector<double>(3, 0.19), dd, corr, noise);
  DoubleDifferenceGroupEdge single(x, nRef, others, ranges, 0.19, dd, corr, noise);
  Eigen::VectorXd rs(3), r1(3);
  same.evaluateError(rs, nullptr);
  single.evaluateError(r1, nullptr);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(rs(k), r1(k)) << k;
  EXPECT_EQ(same.otherWavelength_m(2), 0.19);
  EXPECT_THROW(DoubleDifferenceGroupEdge(x, nRef, others, ranges, 0.19, std::vector<double>(2, 0.19), dd, corr, noise),
               std::invalid_argument);
}

TEST(GraphEdges, NoReverseIsOneSided) {
  Graph g;
  auto* x0 = g.addVertex<PositionVertex>(Eigen::Vector3d(10, 20, 30));
  auto* x1 = g.addVertex<PositionVertex>(Eigen::Vector3d(12, 19, 30));
  const Eigen::Vector3d u = Eigen::Vector3d(1, 0.5, 0).normalized();
  NoReverseEdge e(x0, x1, u, 0.1);
  Eigen::VectorXd r(1);
  e.evaluateError(r, nullptr);
  EXPECT_EQ(r(0), 0.0);  // moving along u (1.5 / |u|): no residual
  expectJacobiansMatch(e, 1e-6, 1e-9);
  x1->setValue(Eigen::Vector3d(7, 19, 31));  // 3 m back along x, 0.5 along y: backward
  e.evaluateError(r, nullptr);
  EXPECT_NEAR(r(0), u.dot(Eigen::Vector3d(-3, -1, 1)), 1e-12);
  EXPECT_LT(r(0), 0.0);
  expectJacobiansMatch(e, 1e-6, 1e-9);
}

TEST(GraphEdges, WhiteJerkAndConstantVelocity) {
  Graph g;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 10.0);
  std::vector<PositionVertex*> x;
  for (int i = 0; i < 4; ++i) x.push_back(g.addVertex<PositionVertex>(Eigen::Vector3d(n(rng), n(rng), n(rng))));
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.5, 1.0).normalized()).toRotationMatrix();
  WhiteJerkEdge jerk(x[0], x[1], x[2], x[3], Eigen::Vector4d(0.0, 1.0, 2.5, 3.0), rot, 0.5, 0.05);
  expectJacobiansMatch(jerk, 0.5, 1e-9);
  // Equal spacing: residual = R (x3 - 3 x2 + 3 x1 - x0) / dt^3; a cubic in t has constant jerk 6 a3.
  WhiteJerkEdge uniform(x[0], x[1], x[2], x[3], Eigen::Vector4d(0.0, 2.0, 4.0, 6.0), Eigen::Matrix3d::Identity(), 1, 1);
  for (int i = 0; i < 4; ++i) {
    const double t = 2.0 * i;
    x[static_cast<size_t>(i)]->setValue(Eigen::Vector3d(0.3 * t * t * t - t, 1.0 + 2.0 * t * t, -0.1 * t * t * t));
  }
  Eigen::VectorXd r(3);
  uniform.evaluateError(r, nullptr);
  EXPECT_NEAR(r(0), 6 * 0.3, 1e-12);
  EXPECT_NEAR(r(1), 0.0, 1e-12);
  EXPECT_NEAR(r(2), -6 * 0.1, 1e-12);

  auto* v0 = g.addVertex<VelocityVertex>(Eigen::Vector3d(1, 2, 3));
  auto* v1 = g.addVertex<VelocityVertex>(Eigen::Vector3d(1.5, 2, 2));
  ConstantVelocityEdge cv(x[0], v0, x[1], v1, 0.5, 0.2);
  expectJacobiansMatch(cv, 0.5, 1e-9);
  // Its full 6x6 noise: information * covariance = I.
  const double q = 0.2, dt = 0.5;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(6, 6);
  for (int a = 0; a < 3; ++a) {
    cov(a, a) = q * dt * dt * dt / 3;
    cov(a, a + 3) = cov(a + 3, a) = q * dt * dt / 2;
    cov(a + 3, a + 3) = q * dt;
  }
  EXPECT_LT((cv.noise().information() * cov - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-9);
}

// ---- lean edge storage: packed whitening, group members, shared linearisation scratch ----------

TEST(GraphEdges, PackedWhiteningEqualsTheDenseSquareRootInformation) {
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  const int m = 7;
  Eigen::MatrixXd a(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) a(i, j) = nd(rng);
  const Eigen::MatrixXd cov = a * a.transpose() + 0.5 * Eigen::MatrixXd::Identity(m, m);
  const Eigen::VectorXd sigmas = (Eigen::VectorXd(m) << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7).finished();
  const Eigen::VectorXd sdSigmas = (Eigen::VectorXd(m + 1) << 0.3, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7).finished();
  for (const NoiseModel& n : {NoiseModel::fromCovariance(cov), NoiseModel::diagonal(sigmas), NoiseModel::isotropic(m, 0.25),
                              NoiseModel::doubleDifference(sdSigmas)}) {
    const Eigen::MatrixXd r = n.sqrtInformation();
    EXPECT_EQ(r.rows(), m);
    if (n.kind() != NoiseModel::Kind::DoubleDifference) {  // that one's square root is symmetric
      EXPECT_LT(r.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 1e-300);  // upper triangular
    }
    Eigen::MatrixXd j(m, 4);
    for (int i = 0; i < m; ++i)
      for (int c = 0; c < 4; ++c) j(i, c) = nd(rng);
    Eigen::VectorXd v = j.col(2);
    const Eigen::MatrixXd expectJ = r * j;
    const Eigen::VectorXd expectV = r * v;
    n.whiten(j);
    n.whiten(v);
    EXPECT_LT((j - expectJ).norm(), 1e-12 * expectJ.norm());
    EXPECT_LT((v - expectV).norm(), 1e-12 * expectV.norm());
    double buffer[m];
    Eigen::Map<Eigen::VectorXd> mapped(buffer, m);
    mapped = j.col(2) * 0.0 + expectJ.col(1);
    Eigen::VectorXd copy = mapped;
    n.whiten(mapped);
    n.whiten(copy);
    EXPECT_EQ(Eigen::VectorXd(mapped), copy);
  }
  // R^T R = Sigma^-1 from the packed values.
  EXPECT_LT((NoiseModel::fromCovariance(cov).information() * cov - Eigen::MatrixXd::Identity(m, m)).norm(), 1e-9);
  // The rank-one DD form: R^T R = (diag(s_k^2) + s_ref^2 1 1^T)^-1, also for a dominant reference
  // sigma (|v| large) and a negligible one (|v| -> 0, where beta's cancellation-free form matters).
  for (double refSigma : {0.3, 30.0, 1e-7}) {
    Eigen::VectorXd sd = sdSigmas;
    sd(0) = refSigma;
    const Eigen::MatrixXd ddCov = doubleDifferenceCovariance(sd);
    EXPECT_LT((NoiseModel::doubleDifference(sd).information() * ddCov - Eigen::MatrixXd::Identity(m, m)).norm(), 1e-9)
        << refSigma;
  }
  EXPECT_THROW(NoiseModel::doubleDifference(Eigen::VectorXd::Constant(1, 0.1)), std::invalid_argument);
  EXPECT_THROW(NoiseModel::doubleDifference(Eigen::Vector3d(0.1, 0.0, 0.2)), std::invalid_argument);
}

TEST(GraphEdges, GroupEdgeEqualsItsSingleDifferencesAndNeedsOneReference) {
  const Scene s;
  Graph g;
  auto [x, nRef, others] = GroupVertices(g, s);
  const SatelliteGeometry ref = s.sat(-12e6, 21e6, 9e6);
  const std::vector<DoubleDifferenceRange> ranges{{ref, s.sat(-20e6, 5e6, 16e6), s.base_m},
                                                  {ref, s.sat(-2e6, 15e6, 21e6), s.base_m}};
  const Eigen::Vector2d dd(3.0, -4.0), corr(0.25, -0.5);
  const Eigen::MatrixXd cov = doubleDifferenceCovariance(Eigen::Vector3d(0.003, 0.004, 0.005));
  DoubleDifferencePhaseGroupEdge e(x, nRef, others, ranges, 0.19, dd, corr, cov);
  Eigen::VectorXd r(2);
  e.evaluateError(r, nullptr);
  for (int k = 0; k < 2; ++k) {
    const double pair = ranges[static_cast<size_t>(k)].value_m(s.rover_m) + corr(k) - dd(k) +
                        0.19 * (nRef->cycles() - others[static_cast<size_t>(k)]->cycles());
    EXPECT_EQ(r(k), pair) << k;  // the shared reference term changes no bit
  }
  std::vector<DoubleDifferenceRange> mixed{ranges[0], {s.sat(-1e6, 2e7, 1e6), s.sat(-2e6, 15e6, 21e6), s.base_m}};
  EXPECT_THROW(DoubleDifferencePhaseGroupEdge(x, nRef, others, mixed, 0.19, dd, corr, cov), std::invalid_argument);
  std::vector<DoubleDifferenceRange> otherBase{ranges[0], {ref, s.sat(-2e6, 15e6, 21e6), s.base_m + Eigen::Vector3d(1, 0, 0)}};
  EXPECT_THROW(DoubleDifferenceCodeGroupEdge(x, otherBase, dd, corr, cov), std::invalid_argument);
}

TEST(GraphEdges, GroupEdgeWithSharedPositionsEqualsTheCopyingOne) {
  // The graph builder's form: satellite and base positions read in place (the store's records).
  const Scene s;
  Graph g;
  auto [x, nRef, others] = GroupVertices(g, s);
  SatelliteGeometry ref, a, b;  // one position per satellite, as the builder has them
  ref.atRover_m = ref.atBase_m = Eigen::Vector3d(-12e6, 21e6, 9e6);
  a.atRover_m = a.atBase_m = Eigen::Vector3d(-20e6, 5e6, 16e6);
  b.atRover_m = b.atBase_m = Eigen::Vector3d(-2e6, 15e6, 21e6);
  const std::vector<DoubleDifferenceRange> ranges{{ref, a, s.base_m}, {ref, b, s.base_m}};
  const std::vector<const Eigen::Vector3d*> sats{&ref.atRover_m, &a.atRover_m, &b.atRover_m};
  const Eigen::Vector2d dd(3.0, -4.0), corr(0.25, -0.5);
  const NoiseModel noise = NoiseModel::doubleDifference(Eigen::Vector3d(0.003, 0.004, 0.005));
  const DoubleDifferenceGroupEdge::SharedPositions shared{sats, s.base_m};
  DoubleDifferenceGroupEdge phase(x, nRef, others, ranges, shared, 0.19, {}, dd, corr, noise);
  DoubleDifferenceGroupEdge phaseCopy(x, nRef, others, ranges, 0.19, dd, corr, noise);
  DoubleDifferenceGroupEdge code(x, nullptr, {}, ranges, shared, 0.0, {}, dd, corr, noise);
  DoubleDifferenceGroupEdge codeCopy(x, ranges, dd, corr, noise);
  EXPECT_TRUE(phase.hasAmbiguities());
  EXPECT_FALSE(code.hasAmbiguities());
  expectJacobiansMatch(phase, 0.5, 1e-8);
  expectJacobiansMatch(code, 0.5, 1e-8);
  Eigen::VectorXd r(2), rc(2);
  phase.evaluateError(r, nullptr);
  phaseCopy.evaluateError(rc, nullptr);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(r(k), rc(k)) << k;
  code.evaluateError(r, nullptr);
  codeCopy.evaluateError(rc, nullptr);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(r(k), rc(k)) << k;
  // In place: a moved satellite moves the residual (nothing was copied).
  a.atRover_m.x() += 1.0;
  code.evaluateError(r, nullptr);
  EXPECT_NE(r(0), rc(0));
  a.atRover_m.x() -= 1.0;
  // Positions that are not the ranges' are refused, as is a missing one.
  const Eigen::Vector3d elsewhere(1e7, 1e7, 1e7);
  const std::vector<const Eigen::Vector3d*> wrong{&ref.atRover_m, &elsewhere, &b.atRover_m};
  EXPECT_THROW(DoubleDifferenceGroupEdge(x, nullptr, {}, ranges, {wrong, s.base_m}, 0.0, {}, dd, corr, noise),
               std::invalid_argument);
  const std::vector<const Eigen::Vector3d*> shorter{&ref.atRover_m, &a.atRover_m};
  EXPECT_THROW(DoubleDifferenceGroupEdge(x, nullptr, {}, ranges, {shorter, s.base_m}, 0.0, {}, dd, corr, noise),
               std::invalid_argument);
  const Eigen::Vector3d otherBase = s.base_m + Eigen::Vector3d(1, 0, 0);
  EXPECT_THROW(DoubleDifferenceGroupEdge(x, nullptr, {}, ranges, {sats, otherBase}, 0.0, {}, dd, corr, noise),
               std::invalid_argument);
}

namespace {
/** Five satellites of one epoch: three of system 0 (GPS-like), two of system 1 (QZSS-like), one
 *  position each (as the builder has them), SD residuals at the base and sigmas. */
struct TwoSystemEpoch {
  std::vector<Eigen::Vector3d> sats{{-12e6, 21e6, 9e6}, {-20e6, 5e6, 16e6}, {-2e6, 15e6, 21e6},
                                    {-16e6, 18e6, -4e6}, {-9e6, 24e6, 2e6}};
  std::vector<double> sd{103.25, -41.5, 7.125, 55.0, -12.75};  // any values: the edges only difference them
  std::vector<double> sigma{0.003, 0.004, 0.005, 0.0035, 0.006};
  std::vector<int> system{0, 0, 0, 1, 1};
  std::vector<InterSystemDifferenceEdge::Member> members(double wavelength) const {
    std::vector<InterSystemDifferenceEdge::Member> m;
    for (std::size_t i = 0; i < sats.size(); ++i) m.push_back({&sats[i], 0.0, sd[i], sigma[i], wavelength, system[i]});
    return m;
  }
};

/** Sum of the edges' Gauss-Newton information J^T W J over `vertices` (others, e.g. a bias held
 *  at its value, left out). */
Eigen::MatrixXd information(const std::vector<const Edge*>& edges, const std::vector<const Vertex*>& vertices) {
  std::vector<int> offset;
  int n = 0;
  for (const Vertex* v : vertices) offset.push_back(n), n += v->dimension();
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n, n);
  for (const Edge* e : edges) {
    const_cast<Edge*>(e)->linearize();
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(e->residualDimension(), n);
    for (std::size_t k = 0; k < e->vertices().size(); ++k) {
      const auto it = std::find(vertices.begin(), vertices.end(), e->vertices()[k]);
      if (it == vertices.end()) continue;
      const int o = offset[std::size_t(it - vertices.begin())];
      J.middleCols(o, e->vertices()[k]->dimension()) += e->whitenedJacobian(int(k));
    }
    info += J.transpose() * J;
  }
  return info;
}
}  // namespace

TEST(GraphEdges, InterSystemDifferenceJacobiansAndNoise) {
  const Scene s;
  TwoSystemEpoch ep;
  ep.system = {0, 0, 1, 2, 2};  // three systems, the second with a lone satellite
  std::vector<InterSystemDifferenceEdge::Member> members = ep.members(0.19);
  for (auto& m : members) m.satToBase_m = (*m.sat_m - s.base_m).norm();
  members[4].wavelength_m = 0.25;  // another band's wavelength in the third system
  Graph g;
  auto* x = g.addVertex<PositionVertex>(s.rover_m);
  std::vector<InterSystemBiasVertex*> biases{g.addVertex<InterSystemBiasVertex>(0.7), g.addVertex<InterSystemBiasVertex>(-2.1)};
  std::vector<AmbiguityVertex*> n;
  for (double c : {10.0, -3.0, 44.0, 7.5, 1.2e7}) n.push_back(g.addVertex<AmbiguityVertex>(c));
  InterSystemDifferenceEdge phase(x, biases, n, members, &s.base_m);
  InterSystemDifferenceEdge code(x, biases, {}, members, &s.base_m);
  EXPECT_TRUE(phase.hasAmbiguities());
  EXPECT_FALSE(code.hasAmbiguities());
  EXPECT_EQ(phase.residualDimension(), 2);
  expectJacobiansMatch(phase, 0.5, 1e-8);
  expectJacobiansMatch(code, 0.5, 1e-8);
  // Sigma = diag(1/W_j) + 1/W_0 1 1^T for the contrasts of the system means.
  double w[3] = {0, 0, 0};
  for (const auto& m : members) w[m.system] += 1.0 / (m.sigma_m * m.sigma_m);
  Eigen::Matrix2d cov;
  cov << 1 / w[1] + 1 / w[0], 1 / w[0], 1 / w[0], 1 / w[2] + 1 / w[0];
  EXPECT_LT((phase.noise().information() * cov - Eigen::Matrix2d::Identity()).norm(), 1e-9);
  // Row j: mu_0 - mu_j + beta_j, mu the weighted means of y_i = lambda_i N_i + rho change - sd_i.
  Eigen::VectorXd r(2);
  phase.evaluateError(r, nullptr);
  double mu[3] = {0, 0, 0};
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto& m = members[i];
    const double y = m.wavelength_m * n[i]->cycles() +
                     DoubleDifferenceRange::rangeChange_m(*m.sat_m, m.satToBase_m, s.rover_m, s.base_m) - m.sd_m;
    mu[m.system] += y / (m.sigma_m * m.sigma_m) / w[m.system];
  }
  EXPECT_NEAR(r(0), mu[0] - mu[1] + 0.7, 1e-7);  // ~1e6 m terms (the 1.2e7-cycle ambiguity)
  EXPECT_NEAR(r(1), mu[0] - mu[2] - 2.1, 1e-7);
  // A system without a member, or members out of system order, are refused.
  std::vector<InterSystemDifferenceEdge::Member> unsorted = members;
  std::swap(unsorted[0], unsorted[4]);
  EXPECT_THROW(InterSystemDifferenceEdge(x, biases, {}, unsorted, &s.base_m), std::invalid_argument);
  std::vector<InterSystemDifferenceEdge::Member> twoSystems(members.begin(), members.begin() + 3);
  EXPECT_THROW(InterSystemDifferenceEdge(x, biases, {}, twoSystems, &s.base_m), std::invalid_argument);
}

TEST(GraphEdges, GroupsAndTheInterSystemDifferenceCarryOneCommonReferenceSet) {
  // Per-system DD groups plus the contrast of the system means (bias at its true value, 0) hold
  // the same information and cost as one DD group over both systems against one reference: the
  // weighted mean of a system's SDs is uncorrelated with its DD contrasts.
  const Scene s;
  const TwoSystemEpoch ep;
  Graph g;
  auto* x = g.addVertex<PositionVertex>(s.rover_m + Eigen::Vector3d(0.31, -0.12, 0.47));
  std::vector<AmbiguityVertex*> n;
  for (double c : {10.2, -3.1, 44.05, 7.5, -8.4}) n.push_back(g.addVertex<AmbiguityVertex>(c));
  auto* bias = g.addVertex<InterSystemBiasVertex>(0.0);
  const double lambda = 0.19;
  auto geometry = [&](std::size_t i) {
    SatelliteGeometry sg;
    sg.atRover_m = sg.atBase_m = ep.sats[i];
    return sg;
  };
  auto group = [&](std::vector<std::size_t> idx) {
    std::vector<DoubleDifferenceRange> ranges;
    std::vector<AmbiguityVertex*> others;
    Eigen::VectorXd dd(idx.size() - 1), sig(idx.size());
    sig(0) = ep.sigma[idx[0]];
    for (std::size_t k = 1; k < idx.size(); ++k) {
      ranges.emplace_back(geometry(idx[0]), geometry(idx[k]), s.base_m);
      others.push_back(n[idx[k]]);
      dd(Eigen::Index(k - 1)) = ep.sd[idx[0]] - ep.sd[idx[k]];
      sig(Eigen::Index(k)) = ep.sigma[idx[k]];
    }
    return std::make_unique<DoubleDifferencePhaseGroupEdge>(x, n[idx[0]], others, ranges, lambda, dd,
                                                            Eigen::VectorXd::Zero(dd.size()), doubleDifferenceCovariance(sig));
  };
  const auto gps = group({0, 1, 2}), qzss = group({3, 4}), common = group({0, 1, 2, 3, 4});
  std::vector<InterSystemDifferenceEdge::Member> members = ep.members(lambda);
  for (auto& m : members) m.satToBase_m = (*m.sat_m - s.base_m).norm();
  const InterSystemDifferenceEdge cross(x, {bias}, n, members, &s.base_m);
  const double split = gps->squaredWhitenedNorm() + qzss->squaredWhitenedNorm() + cross.squaredWhitenedNorm();
  EXPECT_NEAR(split, common->squaredWhitenedNorm(), 1e-9 * common->squaredWhitenedNorm());
  const std::vector<const Vertex*> unknowns{x, n[0], n[1], n[2], n[3], n[4]};
  const Eigen::MatrixXd a = information({gps.get(), qzss.get(), &cross}, unknowns);
  const Eigen::MatrixXd b = information({common.get()}, unknowns);
  EXPECT_LT((a - b).norm(), 1e-9 * b.norm());
  // Without the inter-system edge the groups miss exactly that information (rank one).
  const Eigen::MatrixXd groupsOnly = information({gps.get(), qzss.get()}, unknowns);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> missing(b - groupsOnly);
  EXPECT_GT(missing.eigenvalues().maxCoeff(), 1e-3 * b.norm());
  EXPECT_LT(missing.eigenvalues()(missing.eigenvalues().size() - 2), 1e-9 * b.norm());
}

TEST(GraphEdges, NoiseModelCopiesAreDeep) {
  // The packed values are an owned array: a copy must not share (or lose) them.
  NoiseModel copy = NoiseModel::isotropic(1, 1.0);
  {
    const NoiseModel dd = NoiseModel::doubleDifference(Eigen::Vector3d(0.003, 0.004, 0.005));
    copy = dd;
    const NoiseModel constructed(dd);
    EXPECT_EQ(constructed.sqrtInformation(), dd.sqrtInformation());
  }
  const NoiseModel expected = NoiseModel::doubleDifference(Eigen::Vector3d(0.003, 0.004, 0.005));
  EXPECT_EQ(copy.kind(), NoiseModel::Kind::DoubleDifference);
  EXPECT_EQ(copy.sqrtInformation(), expected.sqrtInformation());
  const NoiseModel full = NoiseModel::fromCovariance((Eigen::Matrix2d() << 4.0, 1.0, 1.0, 3.0).finished());
  NoiseModel fullCopy(full);
  EXPECT_EQ(fullCopy.information(), full.information());
  NoiseModel moved(std::move(fullCopy));
  EXPECT_EQ(moved.information(), full.information());
}

TEST(GraphEdges, LinearizationWorkspaceSharesOneScratchPerShape) {
  const Scene s;
  Graph g;
  auto* x = g.addVertex<PositionVertex>(s.rover_m);
  auto* y = g.addVertex<PositionVertex>(s.rover_m + Eigen::Vector3d(1, 2, 3));
  auto* n = g.addVertex<AmbiguityVertex>(1.0);
  auto* p1 = g.addEdge<PositionPriorEdge>(x, Eigen::Vector3d(s.rover_m + Eigen::Vector3d(0.1, 0, 0)), NoiseModel::isotropic(3, 0.1));
  auto* p2 = g.addEdge<PositionPriorEdge>(y, s.rover_m, NoiseModel::diagonal(Eigen::Vector3d(0.1, 0.2, 0.3)));
  auto* d = g.addEdge<PositionDifferenceEdge>(x, y, Eigen::Vector3d(1, 2, 2.5), NoiseModel::isotropic(3, 0.01));
  auto* a = g.addEdge<AmbiguityPriorEdge>(n, 1.5, 0.1);
  LinearizationWorkspace ws;
  Linearization* l1 = &ws.forEdge(*p1);
  EXPECT_EQ(&ws.forEdge(*p2), l1);  // same shape (3 rows, one 3-D vertex)
  EXPECT_NE(&ws.forEdge(*d), l1);
  EXPECT_NE(&ws.forEdge(*a), l1);
  EXPECT_EQ(&ws.forEdge(*p1), l1);
  EXPECT_EQ(ws.shapes(), 3u);
  // Into the shared scratch or the edge's own storage: the same numbers.
  for (Edge* e : {static_cast<Edge*>(p1), static_cast<Edge*>(p2), static_cast<Edge*>(d), static_cast<Edge*>(a)}) {
    Linearization& lin = ws.forEdge(*e);
    for (auto& j : lin.jacobians) j.setConstant(7.0);  // stale values of another edge must not leak
    e->linearize(lin);
    e->linearize();
    EXPECT_EQ(lin.residual, e->whitenedResidual());
    for (int v = 0; v < static_cast<int>(e->vertices().size()); ++v)
      EXPECT_EQ(lin.jacobians[static_cast<size_t>(v)], e->whitenedJacobian(v));
    EXPECT_DOUBLE_EQ(lin.residual.squaredNorm(), e->squaredWhitenedNorm());
  }
}
