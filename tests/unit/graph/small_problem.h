#pragma once
// A small nonlinear RTK-like graph in a local Cartesian frame (base at the origin, satellites
// 2e7 m away, so positions of ~100 m can be compared to 1e-9 m), plus a dense Gauss-Newton
// reference built from the same edges' whitened Jacobians.
#include <gss/graph/edges.h>
#include <gss/graph/graph.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace gss::graph::test_support {

struct SmallProblem {
  Graph graph;
  std::vector<PositionVertex*> positions;
  std::vector<AmbiguityVertex*> ambiguities;  // one per satellite, [0] is the fixed pivot
  std::vector<Eigen::Vector3d> truth_m;
};

/** `referenceSatellite` picks the DD reference; the SD measurements are the same for any choice. */
inline std::unique_ptr<SmallProblem> makeSmallProblem(int referenceSatellite = 0, unsigned seed = 7) {
  constexpr double kPi = 3.14159265358979, kLambda_m = 0.19;
  constexpr int kSats = 6, kEpochs = 12;
  auto p = std::make_unique<SmallProblem>();
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d base = Eigen::Vector3d::Zero();
  std::vector<double> trueN;
  for (int s = 0; s < kSats; ++s) {
    trueN.push_back(std::round(50.0 * gauss(rng)));
    p->ambiguities.push_back(p->graph.addVertex<AmbiguityVertex>(trueN.back() + (s == 0 ? 0.0 : 2.0 * gauss(rng))));
  }
  p->ambiguities[0]->setFixed(true);
  for (int k = 0; k < kEpochs; ++k) {
    const Eigen::Vector3d truth(100.0 + 20.0 * k, -50.0 + 3.0 * k * k, 10.0 + k);
    p->truth_m.push_back(truth);
    p->positions.push_back(p->graph.addVertex<PositionVertex>(truth + 3.0 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng))));
    std::vector<SatelliteGeometry> sat(kSats);
    Eigen::VectorXd sdPhase(kSats), sdSigma(kSats);
    for (int s = 0; s < kSats; ++s) {
      const double az = 2.0 * kPi * s / kSats + 0.15 * k, el = (20.0 + 11.0 * s) * kPi / 180.0;
      sat[s].atRover_m = 2e7 * Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
      sat[s].atBase_m = sat[s].atRover_m;
      sdSigma(s) = 0.003 / std::sin(el);
      const double sdRange = geometricRange_m(sat[s].atRover_m, truth) - geometricRange_m(sat[s].atBase_m, base);
      sdPhase(s) = kLambda_m * trueN[s] + sdRange + sdSigma(s) * gauss(rng);
    }
    // Code: per-pair DDs against satellite 0 whatever the phase reference, independent noise.
    for (int s = 1; s < kSats; ++s) {
      const DoubleDifferenceRange range(sat[0], sat[s], base);
      p->graph.addEdge<DoubleDifferenceCodeEdge>(p->positions.back(), range, range.value_m(truth) + 0.3 * gauss(rng), 0.0, 0.3);
    }
    const int r = referenceSatellite;
    std::vector<DoubleDifferenceRange> ranges;
    std::vector<AmbiguityVertex*> others;
    Eigen::VectorXd dd(kSats - 1), sigmas(kSats);
    sigmas(0) = sdSigma(r);
    int row = 0;
    for (int s = 0; s < kSats; ++s) {
      if (s == r) continue;
      ranges.emplace_back(sat[r], sat[s], base);
      others.push_back(p->ambiguities[s]);
      dd(row) = sdPhase(r) - sdPhase(s);
      sigmas(row + 1) = sdSigma(s);
      ++row;
    }
    p->graph.addEdge<DoubleDifferencePhaseGroupEdge>(p->positions.back(), p->ambiguities[r], others, ranges, kLambda_m, dd,
                                                     Eigen::VectorXd::Zero(kSats - 1), doubleDifferenceCovariance(sigmas));
  }
  return p;
}

/** Dense stacked whitened Jacobian A (weights applied as sqrt(w)) and residual b at the current values. */
inline void denseLinearSystem(Graph& g, Eigen::MatrixXd& a, Eigen::VectorXd& b) {
  const int n = g.numberUnknowns();
  int rows = 0;
  for (const auto& e : g.edges()) rows += e->residualDimension();
  a = Eigen::MatrixXd::Zero(rows, n);
  b = Eigen::VectorXd::Zero(rows);
  int r0 = 0;
  for (const auto& e : g.edges()) {
    e->linearize();
    const double sw = std::sqrt(e->irlsWeight());
    const int m = e->residualDimension();
    b.segment(r0, m) = sw * e->whitenedResidual();
    for (size_t v = 0; v < e->vertices().size(); ++v) {
      const Vertex* vx = e->vertices()[v];
      if (!vx->fixed()) a.block(r0, vx->stateOffset(), m, vx->dimension()) = sw * e->whitenedJacobian(static_cast<int>(v));
    }
    r0 += m;
  }
}

/** Dense Gauss-Newton (Eigen LDLT on A^T A) to convergence; returns the final state vector. */
inline Eigen::VectorXd denseGaussNewton(Graph& g, int iterations = 30) {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  for (int it = 0; it < iterations; ++it) {
    denseLinearSystem(g, a, b);
    const Eigen::VectorXd dx = (a.transpose() * a).ldlt().solve(-a.transpose() * b);
    for (const auto& v : g.vertices())
      if (!v->fixed()) v->plus(dx.data() + v->stateOffset());
    if (dx.norm() < 1e-14) break;
  }
  Eigen::VectorXd x(g.numberUnknowns());
  for (const auto& v : g.vertices())
    if (!v->fixed()) x.segment(v->stateOffset(), v->dimension()) = Eigen::Map<const Eigen::VectorXd>(v->data(), v->dimension());
  return x;
}

}  // namespace gss::graph::test_support
