#include "gss/rtk/lambda.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace gss::rtk {

namespace {
double roundHalfAway(double x) { return std::floor(x + 0.5); }
double signOf(double x) { return x <= 0.0 ? -1.0 : 1.0; }

/** Integer Gauss transformation making |L(i,j)| <= 1/2 (column j reduced by column i). */
void gaussTransform(Eigen::MatrixXd& L, Eigen::MatrixXd& Z, int i, int j) {
  const double mu = roundHalfAway(L(i, j));
  if (mu == 0.0) return;
  const int n = int(L.rows());
  for (int k = i; k < n; ++k) L(k, j) -= mu * L(k, i);
  Z.col(j) -= mu * Z.col(i);
}

/** Swaps conditional variances j and j+1 (LAMBDA permutation), updating L, D and Z. */
void permute(Eigen::MatrixXd& L, Eigen::VectorXd& D, int j, double del, Eigen::MatrixXd& Z) {
  const int n = int(L.rows());
  const double eta = D(j) / del;
  const double lam = D(j + 1) * L(j + 1, j) / del;
  D(j) = eta * D(j + 1);
  D(j + 1) = del;
  for (int k = 0; k < j; ++k) {
    const double a0 = L(j, k), a1 = L(j + 1, k);
    L(j, k) = -L(j + 1, j) * a0 + a1;
    L(j + 1, k) = eta * a0 + lam * a1;
  }
  L(j + 1, j) = lam;
  for (int k = j + 2; k < n; ++k) std::swap(L(k, j), L(k, j + 1));
  Z.col(j).swap(Z.col(j + 1));
}
}  // namespace

bool LambdaSolver::factorLtDL(const Eigen::MatrixXd& Qin, Eigen::MatrixXd& L, Eigen::VectorXd& D) {
  const int n = int(Qin.rows());
  Eigen::MatrixXd Q = Qin;
  L.setZero(n, n);
  D.resize(n);
  // From the last row up: D_i is the variance of a_i conditioned on a_{i+1..n} reversed order,
  // matching the search's order (k = n-1 first).
  for (int i = n - 1; i >= 0; --i) {
    D(i) = Q(i, i);
    if (!(D(i) > 0.0) || !std::isfinite(D(i))) return false;
    const double a = std::sqrt(D(i));
    for (int j = 0; j <= i; ++j) L(i, j) = Q(i, j) / a;
    for (int j = 0; j < i; ++j)
      for (int k = 0; k <= j; ++k) Q(j, k) -= L(i, k) * L(i, j);
    for (int j = 0; j <= i; ++j) L(i, j) /= L(i, i);
  }
  return true;
}

void LambdaSolver::reduce(Eigen::MatrixXd& L, Eigen::VectorXd& D, Eigen::MatrixXd& Z) {
  const int n = int(L.rows());
  Z.setIdentity(n, n);
  int j = n - 2, k = n - 2;
  while (j >= 0) {
    if (j <= k)
      for (int i = j + 1; i < n; ++i) gaussTransform(L, Z, i, j);
    const double del = D(j) + L(j + 1, j) * L(j + 1, j) * D(j + 1);
    if (del + 1e-6 < D(j + 1)) {  // swap makes the later (searched-first) variance smaller
      permute(L, D, j, del, Z);
      k = j;
      j = n - 2;
    } else {
      --j;
    }
  }
}

bool LambdaSolver::search(const Eigen::MatrixXd& L, const Eigen::VectorXd& D, const Eigen::VectorXd& zs, int m,
                          Eigen::MatrixXd& zn, Eigen::VectorXd& s) {
  const int n = int(L.rows());
  constexpr int kMaxIterations = 10000000;  // bounds the search on pathological input
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd dist(n), zb(n), z(n), step(n);
  zn.setZero(n, m);
  s.setZero(m);
  int found = 0, imax = 0;
  double maxdist = std::numeric_limits<double>::infinity();

  int k = n - 1;
  dist(k) = 0.0;
  zb(k) = zs(k);
  z(k) = roundHalfAway(zb(k));
  double y = zb(k) - z(k);
  step(k) = signOf(y);
  for (int iter = 0; iter < kMaxIterations; ++iter) {
    const double newdist = dist(k) + y * y / D(k);
    if (newdist < maxdist) {
      if (k != 0) {  // descend one level: condition the next ambiguity on the chosen ones
        --k;
        dist(k) = newdist;
        for (int i = 0; i <= k; ++i) S(k, i) = S(k + 1, i) + (z(k + 1) - zb(k + 1)) * L(k + 1, i);
        zb(k) = zs(k) + S(k, k);
        z(k) = roundHalfAway(zb(k));
        y = zb(k) - z(k);
        step(k) = signOf(y);
      } else {  // a full candidate
        if (found < m) {
          if (found == 0 || newdist > s(imax)) imax = found;
          zn.col(found) = z;
          s(found++) = newdist;
        } else {
          if (newdist < s(imax)) {
            zn.col(imax) = z;
            s(imax) = newdist;
            for (int i = imax = 0; i < m; ++i)
              if (s(imax) < s(i)) imax = i;
          }
          maxdist = s(imax);
        }
        if (found == m) maxdist = s(imax);
        z(0) += step(0);  // next nearest integer at this level (zig-zag)
        y = zb(0) - z(0);
        step(0) = -step(0) - signOf(step(0));
      }
    } else {  // ascend
      if (k == n - 1) break;
      ++k;
      z(k) += step(k);
      y = zb(k) - z(k);
      step(k) = -step(k) - signOf(step(k));
    }
  }
  if (found < 1) return false;
  // Sort the candidates by squared norm.
  std::vector<int> order(found);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s(a) < s(b); });
  Eigen::MatrixXd zsorted(n, found);
  Eigen::VectorXd ssorted(found);
  for (int i = 0; i < found; ++i) {
    zsorted.col(i) = zn.col(order[i]);
    ssorted(i) = s(order[i]);
  }
  zn = zsorted;
  s = ssorted;
  return true;
}

double LambdaSolver::bootstrapSuccessRate(const Eigen::VectorXd& D) {
  double p = 1.0;
  for (int i = 0; i < D.size(); ++i) p *= std::erf(1.0 / (2.0 * std::sqrt(2.0 * D(i))));  // 2 Phi(x) - 1 = erf(x/sqrt2)
  return p;
}

IntegerSolution LambdaSolver::solve(const Eigen::VectorXd& a, const Eigen::MatrixXd& Q, int m) {
  IntegerSolution out;
  const int n = int(a.size());
  if (n == 0 || Q.rows() != n || Q.cols() != n || m < 1 || !a.allFinite() || !Q.allFinite()) return out;
  if (!factorLtDL(Q, L_, D_)) return out;
  reduce(L_, D_, Z_);
  zFloat_ = Z_.transpose() * a;
  if (!search(L_, D_, zFloat_, m, zCand_, sCand_)) return out;
  // Back to the original space: a_int = Z^-T z (Z is unimodular, so the result is integer).
  const Eigen::MatrixXd ZtInv = Z_.transpose().fullPivLu().inverse();
  out.best = (ZtInv * zCand_.col(0)).array().round().matrix();
  out.bestSquaredNorm = sCand_(0);
  if (zCand_.cols() > 1) {
    out.secondBest = (ZtInv * zCand_.col(1)).array().round().matrix();
    out.secondSquaredNorm = sCand_(1);
  } else {
    out.secondBest = out.best;
    out.secondSquaredNorm = out.bestSquaredNorm;
  }
  out.bootstrapSuccessRate = bootstrapSuccessRate(D_);
  out.ok = true;
  return out;
}

}  // namespace gss::rtk
