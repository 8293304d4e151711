// bench_graph: times the sparse optimiser core on an RTK-shaped graph (default 20000 epochs x 3
// position unknowns + ~210 SD-ambiguity arcs, 21 satellites = 20 DDs per epoch, DD code, white-jerk
// motion): assembly of H (block slots), CHOLMOD symbolic analysis, numeric factorisation and
// solve per ordering, then the marginals. Usage: bench_graph [epochs]
#include "../unit/graph/rtk_shaped_problem.h"

#include <gss/graph/marginals.h>
#include <gss/graph/normal_equations.h>
#include <gss/graph/sparse_cholesky.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace gss::graph;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  test_support::RtkShapedOptions o;
  o.epochs = argc > 1 ? std::atoi(argv[1]) : 20000;
  o.satellites = 21;
  o.arcsPerSatellite = 9;
  o.motionEdges = true;
  auto t = Clock::now();
  auto p = test_support::makeRtkShapedProblem(o);
  const double build_s = since(t);
  t = Clock::now();
  NormalEquations ne(p->graph);
  const double pattern_s = since(t);
  t = Clock::now();
  ne.assemble();
  const double assemble_s = since(t);
  std::printf("graph: %d epochs, %zu arcs, %zu edges, %d unknowns, nnz(H upper) %ld\n", o.epochs, p->arcs.size(),
              p->graph.edges().size(), ne.size(), static_cast<long>(ne.hessian().nonZeros()));
  std::printf("build graph %.3f s, pattern + slots %.3f s, assemble (linearise + fill) %.3f s\n", build_s, pattern_s,
              assemble_s);
  std::printf("| ordering | factorisation | analyse [s] | factorize [s] | solve [s] | nnz(L) | flops |\n"
              "|---|---|---|---|---|---|---|\n");
  const Eigen::VectorXd rhs = -ne.gradient();
  struct Case {
    Ordering ordering;
    Factorization kind;
    const char* name;
  };
  for (const Case& c : {Case{Ordering::CholmodDefault, Factorization::Supernodal, "supernodal"},
                        Case{Ordering::Amd, Factorization::Supernodal, "supernodal"},
                        Case{Ordering::Metis, Factorization::Supernodal, "supernodal"},
                        Case{Ordering::Nesdis, Factorization::Simplicial, "simplicial"},
                        Case{Ordering::Nesdis, Factorization::Supernodal, "supernodal"}}) {
    const Ordering ord = c.ordering;
    SparseCholesky solver(ord, c.kind);
    t = Clock::now();
    solver.analyze(ne.hessian());
    const double analyse_s = since(t);
    double factor_s = 1e9, solve_s = 1e9;
    Eigen::VectorXd dx;
    for (int rep = 0; rep < 3; ++rep) {  // best of 3
      t = Clock::now();
      if (!solver.factorize(ne.hessian(), 1e-9)) {
        std::printf("%s: not positive definite\n", orderingName(ord));
        return 1;
      }
      factor_s = std::min(factor_s, since(t));
      t = Clock::now();
      solver.solve(rhs, dx);
      solve_s = std::min(solve_s, since(t));
    }
    std::printf("| %s | %s | %.3f | %.3f | %.3f | %.3g | %.3g |\n", orderingName(ord), c.name, analyse_s, factor_s, solve_s,
                solver.factorNonZeros(), solver.factorFlops());
    if (ord == Ordering::Nesdis) {
      solver.factorize(ne.hessian(), 0.0);
      const Marginals m(ne, solver);
      std::vector<const Vertex*> positions(p->positions.begin(), p->positions.end());
      t = Clock::now();
      const auto blocks = m.blockDiagonal(positions);
      const double takahashi_s = since(t);
      std::vector<const Vertex*> amb;
      for (auto* a : p->arcs)
        if (!a->fixed() && amb.size() < 60) amb.push_back(a);
      t = Clock::now();
      const Eigen::MatrixXd cov = m.jointCovariance(amb);
      const double joint_s = since(t);
      std::printf("marginals (NESDIS, %s): %zu position 3x3 blocks by selected inversion %.3f s; joint 60x60 "
                  "ambiguity covariance by 60 forward paths %.3f s (first sigma %.4f m, %.4f cyc)\n",
                  c.name, blocks.size(), takahashi_s, joint_s, std::sqrt(blocks[0](0, 0)), std::sqrt(cov(0, 0)));
    }
  }
  return 0;
}
