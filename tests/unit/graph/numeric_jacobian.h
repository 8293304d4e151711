#pragma once
// Analytic edge Jacobians against central numerical differentiation (shared by the edge tests).
#include <gss/graph/edge.h>

#include <gtest/gtest.h>

namespace gss::graph::test_support {

// Central differences over every component of every vertex; h large enough that the rounding
// error of ~2e7 m ranges (2e7 * 1e-16 / h) stays far below the 6e-6 Sagnac terms we must see.
inline void expectJacobiansMatch(const Edge& e, double h, double tolerance) {
  const int m = e.residualDimension();
  Edge::Jacobians analytic;
  for (const Vertex* v : e.vertices()) analytic.emplace_back(Eigen::MatrixXd::Constant(m, v->dimension(), 1e300));
  Eigen::VectorXd r0(m), rPlus(m), rMinus(m);
  e.evaluateError(r0, &analytic);
  for (size_t vi = 0; vi < e.vertices().size(); ++vi) {
    Vertex* v = e.vertices()[vi];
    for (int c = 0; c < v->dimension(); ++c) {
      const double saved = v->data()[c];
      v->data()[c] = saved + h;
      e.evaluateError(rPlus, nullptr);
      v->data()[c] = saved - h;
      e.evaluateError(rMinus, nullptr);
      v->data()[c] = saved;
      const Eigen::VectorXd numeric = (rPlus - rMinus) / (2.0 * h);
      for (int row = 0; row < m; ++row)
        EXPECT_NEAR(analytic[vi](row, c), numeric(row), tolerance)
            << e.typeName() << " vertex " << vi << " (" << v->typeName() << ") component " << c << " row " << row;
    }
  }
}

}  // namespace gss::graph::test_support
