#pragma once
// Synthetic RTK-shaped graph for the graph tests and bench_graph: one position vertex per epoch,
// one SD-ambiguity vertex per satellite arc (slips staggered between satellites), per epoch one
// DoubleDifferencePhaseGroupEdge (reference = satellite 0) whose noise is simulated from
// independent SD noise (so its full covariance is the exact model), per-pair DD code edges with
// independent noise, optional white-jerk edges. The first arc of satellite 0 is the fixed pivot
// (gauge: DDs see only differences of SD ambiguities).
#include <gss/gnss/geodesy.h>
#include <gss/graph/edges.h>
#include <gss/graph/graph.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace gss::graph::test_support {

struct RtkShapedOptions {
  int epochs = 2000;
  int satellites = 12;
  int arcsPerSatellite = 5;
  double phaseSigmaZenith_m = 0.003;
  double codeSigma_m = 0.3;
  bool codeEdges = true;
  bool motionEdges = false;
  double initialPositionError_m = 1.0;
  double initialAmbiguityError_cyc = 3.0;
  unsigned seed = 1;
};

struct RtkShapedProblem {
  Graph graph;
  std::vector<PositionVertex*> positions;
  std::vector<AmbiguityVertex*> arcs;
  std::vector<Eigen::Vector3d> truePositions_m;
  std::vector<double> trueAmbiguities_cyc;
};

inline std::unique_ptr<RtkShapedProblem> makeRtkShapedProblem(const RtkShapedOptions& o) {
  constexpr double kPi = 3.14159265358979;
  constexpr double kWavelength_m = 0.190293672798;  // GPS L1
  auto p = std::make_unique<RtkShapedProblem>();
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_int_distribution<int> integer(-1000, 1000);

  gnss::Geodetic origin{35.0 * kPi / 180.0, 137.0 * kPi / 180.0, 50.0};
  const Eigen::Vector3d base_m = gnss::geodeticToEcef(origin);
  const Eigen::Matrix3d enuToEcef = gnss::ecefToEnuRotation(origin).transpose();

  // Arcs: satellite s breaks every epochs/arcsPerSatellite epochs, staggered by s.
  const int arcLength = (o.epochs + o.arcsPerSatellite - 1) / o.arcsPerSatellite;
  auto arcIndex = [&](int s, int k) {
    const int shift = (s * arcLength) / o.satellites;
    const int a = (k + shift) / arcLength;
    return s * (o.arcsPerSatellite + 1) + a;  // +1: staggering makes one more arc at the end
  };
  const int totalArcs = o.satellites * (o.arcsPerSatellite + 1);
  std::vector<AmbiguityVertex*> arcVertex(static_cast<size_t>(totalArcs), nullptr);
  std::vector<double> arcTruth(static_cast<size_t>(totalArcs), 0.0);
  auto arc = [&](int s, int k) {
    const int a = arcIndex(s, k);
    if (!arcVertex[static_cast<size_t>(a)]) {
      const double truth = integer(rng);
      const bool pivot = p->arcs.empty();  // the very first arc (satellite 0 at epoch 0)
      arcVertex[static_cast<size_t>(a)] = p->graph.addVertex<AmbiguityVertex>(
          truth + (pivot ? 0.0 : o.initialAmbiguityError_cyc * gauss(rng)));
      arcVertex[static_cast<size_t>(a)]->setFixed(pivot);
      arcTruth[static_cast<size_t>(a)] = truth;
      p->arcs.push_back(arcVertex[static_cast<size_t>(a)]);
      p->trueAmbiguities_cyc.push_back(truth);
    }
    return arcVertex[static_cast<size_t>(a)];
  };

  std::vector<SatelliteGeometry> sats(static_cast<size_t>(o.satellites));
  std::vector<double> sdSigma(static_cast<size_t>(o.satellites));
  for (int k = 0; k < o.epochs; ++k) {
    const double t = k;  // 1 Hz
    const double angle = 0.02 * t;  // rover on a 500 m circle, 10 m/s
    const Eigen::Vector3d enu(500.0 * std::cos(angle), 500.0 * std::sin(angle), 2.0 * std::sin(0.01 * t));
    const Eigen::Vector3d truth = base_m + enuToEcef * enu;
    p->truePositions_m.push_back(truth);
    Eigen::Vector3d start = truth;
    for (int c = 0; c < 3; ++c) start(c) += o.initialPositionError_m * gauss(rng);
    p->positions.push_back(p->graph.addVertex<PositionVertex>(start));

    for (int s = 0; s < o.satellites; ++s) {
      const double az = 2.0 * kPi * s / o.satellites + 2e-4 * t;
      const double el = (15.0 + 60.0 * ((s * 7) % o.satellites) / o.satellites) * kPi / 180.0 + 1e-4 * t;
      const Eigen::Vector3d los(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
      sats[static_cast<size_t>(s)].atRover_m = base_m + enuToEcef * (2.02e7 * los);
      sats[static_cast<size_t>(s)].atBase_m = sats[static_cast<size_t>(s)].atRover_m;
      sdSigma[static_cast<size_t>(s)] = o.phaseSigmaZenith_m / std::sin(el);
    }
    // SD phase noise -> DD noise eps_0 - eps_j, exactly the covariance the group edge assumes.
    std::vector<double> sdNoise(static_cast<size_t>(o.satellites));
    for (int s = 0; s < o.satellites; ++s) sdNoise[static_cast<size_t>(s)] = sdSigma[static_cast<size_t>(s)] * gauss(rng);
    const int m = o.satellites - 1;
    std::vector<DoubleDifferenceRange> ranges;
    std::vector<AmbiguityVertex*> others;
    Eigen::VectorXd phase(m), corr = Eigen::VectorXd::Zero(m);
    Eigen::VectorXd sigmas(o.satellites);
    AmbiguityVertex* ref = arc(0, k);
    const double refTruth = arcTruth[static_cast<size_t>(arcIndex(0, k))];
    for (int s = 0; s < o.satellites; ++s) sigmas(s) = sdSigma[static_cast<size_t>(s)];
    for (int j = 1; j < o.satellites; ++j) {
      ranges.emplace_back(sats[0], sats[static_cast<size_t>(j)], base_m);
      AmbiguityVertex* nj = arc(j, k);
      others.push_back(nj);
      const double njTruth = arcTruth[static_cast<size_t>(arcIndex(j, k))];
      phase(j - 1) = kWavelength_m * (refTruth - njTruth) + ranges.back().value_m(truth) +
                     sdNoise[0] - sdNoise[static_cast<size_t>(j)];
      if (o.codeEdges)
        p->graph.addEdge<DoubleDifferenceCodeEdge>(p->positions.back(), ranges.back(),
                                                   ranges.back().value_m(truth) + o.codeSigma_m * gauss(rng), 0.0,
                                                   o.codeSigma_m);
    }
    p->graph.addEdge<DoubleDifferencePhaseGroupEdge>(p->positions.back(), ref, others, ranges, kWavelength_m, phase,
                                                     corr, doubleDifferenceCovariance(sigmas));
    if (o.motionEdges && k >= 3) {
      const size_t n = p->positions.size();
      p->graph.addEdge<WhiteJerkEdge>(p->positions[n - 4], p->positions[n - 3], p->positions[n - 2], p->positions[n - 1],
                                      Eigen::Vector4d(t - 3, t - 2, t - 1, t), enuToEcef.transpose(), 0.5, 0.05);
    }
  }
  return p;
}

}  // namespace gss::graph::test_support
