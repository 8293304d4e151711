#include <gss/graph/noise_model.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gss::graph {

std::size_t NoiseModel::packedSize() const {
  const std::size_t m = static_cast<std::size_t>(dimension_);
  switch (kind_) {
    case Kind::Isotropic: return 0;
    case Kind::Diagonal: return m;
    case Kind::Full: return m * (m + 1) / 2;
    case Kind::DoubleDifference: return m + 1;
  }
  return 0;
}

NoiseModel::NoiseModel(const NoiseModel& other)
    : kind_(other.kind_), dimension_(other.dimension_), inverseSigma_(other.inverseSigma_) {
  if (other.packed_) {
    const std::size_t n = packedSize();
    packed_ = std::make_unique<double[]>(n);
    std::copy(other.packed_.get(), other.packed_.get() + n, packed_.get());
  }
}

NoiseModel& NoiseModel::operator=(const NoiseModel& other) {
  if (this != &other) *this = NoiseModel(other);
  return *this;
}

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
  n.packed_ = std::make_unique<double[]>(n.packedSize());
  for (int i = 0; i < n.dimension_; ++i) n.packed_[static_cast<size_t>(i)] = 1.0 / sigmas(i);
  return n;
}

NoiseModel NoiseModel::fromSqrtInformation(const Eigen::MatrixXd& upperR) {
  NoiseModel n;
  n.kind_ = Kind::Full;
  n.dimension_ = static_cast<int>(upperR.rows());
  const int m = n.dimension_;
  n.packed_ = std::make_unique<double[]>(n.packedSize());
  std::size_t next = 0;
  for (int i = 0; i < m; ++i)
    for (int k = i; k < m; ++k) n.packed_[next++] = upperR(i, k);
  return n;
}

NoiseModel NoiseModel::doubleDifference(const Eigen::VectorXd& sdSigma_m) {
  if (sdSigma_m.size() < 2 || !(sdSigma_m.array() > 0.0).all())
    throw std::invalid_argument("NoiseModel::doubleDifference: need a reference and >= 1 other, sigmas > 0");
  NoiseModel n;
  n.kind_ = Kind::DoubleDifference;
  n.dimension_ = static_cast<int>(sdSigma_m.size()) - 1;
  const int m = n.dimension_;
  n.packed_ = std::make_unique<double[]>(n.packedSize());
  double t = 0.0;  // |v|^2
  n.packed_[static_cast<size_t>(m)] = sdSigma_m(0);
  for (int k = 0; k < m; ++k) {
    const double inv = 1.0 / sdSigma_m(k + 1), v = sdSigma_m(0) * inv;
    n.packed_[static_cast<size_t>(k)] = inv;
    t += v * v;
  }
  const double root = std::sqrt(1.0 + t);
  n.inverseSigma_ = 1.0 / (root * (1.0 + root));  // beta, free of the cancellation in (1 - 1/root) / t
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
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(dimension_, dimension_);
  for (int i = 0; i < dimension_; ++i) {
    switch (kind_) {
      case Kind::Isotropic: r(i, i) = inverseSigma_; break;
      case Kind::Diagonal: r(i, i) = packed_[static_cast<size_t>(i)]; break;
      case Kind::Full:
        for (int k = i; k < dimension_; ++k) r(i, k) = upper(i, k);
        break;
      case Kind::DoubleDifference: {
        const double* inv = packed_.get();
        const double s0 = packed_[static_cast<size_t>(dimension_)];
        for (int k = 0; k < dimension_; ++k)
          r(i, k) = ((i == k ? 1.0 : 0.0) - inverseSigma_ * (s0 * inv[i]) * (s0 * inv[k])) * inv[k];
        break;
      }
    }
  }
  return r;
}

Eigen::MatrixXd NoiseModel::information() const {
  const Eigen::MatrixXd r = sqrtInformation();
  return r.transpose() * r;
}

void NoiseModel::whitenBlock(double* data, int cols, int ld) const {
  for (int c = 0; c < cols; ++c) {
    double* col = data + static_cast<std::ptrdiff_t>(c) * ld;
    switch (kind_) {
      case Kind::Isotropic:
        for (int i = 0; i < dimension_; ++i) col[i] *= inverseSigma_;
        break;
      case Kind::Diagonal:
        for (int i = 0; i < dimension_; ++i) col[i] = packed_[static_cast<size_t>(i)] * col[i];
        break;
      case Kind::Full:
        // Row i of R m uses rows k >= i only (R upper): top to bottom is safe in place.
        for (int i = 0; i < dimension_; ++i) {
          const double* row = packed_.get() + (i * dimension_ - i * (i - 1) / 2);
          double s = col[i] * row[0];
          for (int k = i + 1; k < dimension_; ++k) s += row[k - i] * col[k];
          col[i] = s;
        }
        break;
      case Kind::DoubleDifference: {
        // u = D^-1/2 col, then col = u - beta v (v . u), v_i = s_0 / s_i formed as when it was stored.
        const double* inv = packed_.get();
        const double s0 = packed_[static_cast<size_t>(dimension_)];
        double dot = 0.0;
        for (int i = 0; i < dimension_; ++i) {
          col[i] *= inv[i];
          dot += (s0 * inv[i]) * col[i];
        }
        const double scale = inverseSigma_ * dot;
        for (int i = 0; i < dimension_; ++i) col[i] -= scale * (s0 * inv[i]);
        break;
      }
    }
  }
}

void NoiseModel::whiten(Eigen::MatrixXd& m) const { whitenBlock(m.data(), static_cast<int>(m.cols()), static_cast<int>(m.rows())); }

void NoiseModel::whiten(Eigen::VectorXd& v) const { whitenBlock(v.data(), 1, static_cast<int>(v.size())); }

void NoiseModel::whiten(Eigen::Map<Eigen::VectorXd> v) const { whitenBlock(v.data(), 1, static_cast<int>(v.size())); }

}  // namespace gss::graph
