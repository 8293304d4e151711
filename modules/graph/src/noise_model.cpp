#include <gss/graph/noise_model.h>

#include <Eigen/Cholesky>
#include <stdexcept>

namespace gss::graph {

NoiseModel NoiseModel::isotropic(int dimension, double sigma) {
  if (!(sigma > 0.0)) throw std::invalid_argument("NoiseModel::isotropic: sigma must be > 0");
  NoiseModel n;
  n.kind_ = Kind::Isotropic;
  n.dimension_ = dimension;
  n.inverseSigma_ = 1.0 / sigma;
  return n;
}

NoiseModel NoiseModel::diagonal(const Eigen::VectorXd& sigmas) {
  if (!(sigmas.array() > 0.0).all()) throw std::invalid_argument("NoiseModel::diagonal: sigmas must be > 0");
  NoiseModel n;
  n.kind_ = Kind::Diagonal;
  n.dimension_ = static_cast<int>(sigmas.size());
  n.inverseSigmas_ = sigmas.cwiseInverse();
  return n;
}

NoiseModel NoiseModel::fromSqrtInformation(const Eigen::MatrixXd& upperR) {
  NoiseModel n;
  n.kind_ = Kind::Full;
  n.dimension_ = static_cast<int>(upperR.rows());
  n.upperR_ = upperR.triangularView<Eigen::Upper>();
  return n;
}

NoiseModel NoiseModel::fromCovariance(const Eigen::MatrixXd& covariance) {
  // Information Lambda = Sigma^-1 = U^T U with U upper triangular: whitened r = U r.
  const Eigen::LLT<Eigen::MatrixXd> covLlt(covariance);
  if (covLlt.info() != Eigen::Success)
    throw std::invalid_argument("NoiseModel::fromCovariance: covariance not positive definite");
  const Eigen::MatrixXd information = covLlt.solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
  const Eigen::LLT<Eigen::MatrixXd> infLlt(0.5 * (information + information.transpose()));
  if (infLlt.info() != Eigen::Success)
    throw std::invalid_argument("NoiseModel::fromCovariance: information not positive definite");
  return fromSqrtInformation(infLlt.matrixU());
}

Eigen::MatrixXd NoiseModel::sqrtInformation() const {
  switch (kind_) {
    case Kind::Isotropic: return inverseSigma_ * Eigen::MatrixXd::Identity(dimension_, dimension_);
    case Kind::Diagonal: return inverseSigmas_.asDiagonal();
    case Kind::Full: break;
  }
  return upperR_;
}

Eigen::MatrixXd NoiseModel::information() const {
  const Eigen::MatrixXd r = sqrtInformation();
  return r.transpose() * r;
}

void NoiseModel::whiten(Eigen::MatrixXd& m) const {
  switch (kind_) {
    case Kind::Isotropic: m *= inverseSigma_; return;
    case Kind::Diagonal: m = inverseSigmas_.asDiagonal() * m; return;
    case Kind::Full: break;
  }
  // Row i of R m uses rows k >= i only (R upper): top to bottom is safe in place.
  for (int i = 0; i < dimension_; ++i) {
    m.row(i) *= upperR_(i, i);
    for (int k = i + 1; k < dimension_; ++k) m.row(i) += upperR_(i, k) * m.row(k);
  }
}

void NoiseModel::whiten(Eigen::VectorXd& v) const {
  switch (kind_) {
    case Kind::Isotropic: v *= inverseSigma_; return;
    case Kind::Diagonal: v.array() *= inverseSigmas_.array(); return;
    case Kind::Full: break;
  }
  for (int i = 0; i < dimension_; ++i) {
    double s = upperR_(i, i) * v(i);
    for (int k = i + 1; k < dimension_; ++k) s += upperR_(i, k) * v(k);
    v(i) = s;
  }
}

}  // namespace gss::graph
