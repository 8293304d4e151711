// The edges the GSSM adds: the code form of the DD group edge and the Doppler displacement group
// edge, against numerical differentiation and hand-computed residuals.
#include <gss/graph/edges.h>
#include <gss/graph/graph.h>

#include <Eigen/LU>

#include <gtest/gtest.h>

#include "numeric_jacobian.h"

using namespace gss::graph;
using gss::graph::test_support::expectJacobiansMatch;

namespace {
const Eigen::Vector3d kBase(-3961904.9, 3348993.8, 3698211.7);
SatelliteGeometry sat(double x, double y, double z) { return {Eigen::Vector3d(x, y, z), Eigen::Vector3d(x, y, z)}; }
}  // namespace

TEST(GssmEdges, CodeGroupJacobianAndResidual) {
  Graph g;
  const Eigen::Vector3d rover = kBase + Eigen::Vector3d(812.3, -431.0, 290.4);
  auto* x = g.addVertex<PositionVertex>(rover);
  const SatelliteGeometry ref = sat(-12e6, 21e6, 9e6);
  std::vector<DoubleDifferenceRange> ranges{{ref, sat(-20e6, 5e6, 16e6), kBase}, {ref, sat(-2e6, 15e6, 21e6), kBase}};
  const double dd0 = ranges[0].value_m(rover), dd1 = ranges[1].value_m(rover);
  const Eigen::VectorXd sigmas = (Eigen::VectorXd(3) << 0.5, 0.8, 1.1).finished();
  DoubleDifferenceCodeGroupEdge e(x, ranges, Eigen::Vector2d(dd0 + 1.0, dd1 - 2.0), Eigen::Vector2d::Zero(),
                                  doubleDifferenceCovariance(sigmas));
  EXPECT_FALSE(e.hasAmbiguities());
  EXPECT_EQ(e.vertices().size(), 1u);
  Eigen::VectorXd r(2);
  e.evaluateError(r, nullptr);
  EXPECT_NEAR(r(0), -1.0, 1e-9);  // r = DDrho(x) - DD
  EXPECT_NEAR(r(1), 2.0, 1e-9);
  expectJacobiansMatch(e, 0.5, 1e-8);
  // Whitened norm = r^T Sigma^-1 r with Sigma = diag(s_k^2) + s_ref^2 11^T.
  const Eigen::MatrixXd cov = doubleDifferenceCovariance(sigmas);
  EXPECT_NEAR(e.squaredWhitenedNorm(), r.dot(cov.inverse() * r), 1e-12);
}

TEST(GssmEdges, DopplerDisplacementGroupJacobianAndResidual) {
  Graph g;
  auto* x0 = g.addVertex<PositionVertex>(kBase + Eigen::Vector3d(10, 20, 30));
  auto* x1 = g.addVertex<PositionVertex>(kBase + Eigen::Vector3d(17, 18, 31));
  Eigen::MatrixXd u(2, 3);
  u << 0.3, -0.2, 0.1, -0.5, 0.4, 0.25;
  const double dt = 0.5;
  // Measured mean range-rate differences consistent with a displacement of (7, -2, 1) m in 0.5 s.
  const Eigen::Vector3d v(14.0, -4.0, 2.0);
  const Eigen::Vector2d z = u * v + Eigen::Vector2d(0.01, -0.02);
  const Eigen::VectorXd sigmas = (Eigen::VectorXd(3) << 0.02, 0.03, 0.05).finished();
  DopplerDisplacementGroupEdge e(x0, x1, dt, u, z, doubleDifferenceCovariance(sigmas));
  Eigen::VectorXd r(2);
  e.evaluateError(r, nullptr);
  EXPECT_NEAR(r(0), -0.01, 1e-9);
  EXPECT_NEAR(r(1), 0.02, 1e-9);
  expectJacobiansMatch(e, 0.5, 1e-9);
  EXPECT_THROW(DopplerDisplacementGroupEdge(x0, x1, 0.0, u, z, doubleDifferenceCovariance(sigmas)), std::invalid_argument);
}
