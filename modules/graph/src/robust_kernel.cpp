#include <gss/graph/robust_kernel.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gss::graph {

RobustKernel::RobustKernel(Type t, double threshold) : type_(t), threshold_(threshold) {
  if (!(threshold > 0.0)) throw std::invalid_argument("RobustKernel: threshold must be > 0");
}

double RobustKernel::rho(double s) const {
  const double k = threshold_;
  switch (type_) {
    case Type::None: return s;
    case Type::Huber: return s <= k * k ? s : 2.0 * k * std::sqrt(s) - k * k;
    case Type::Cauchy: return k * k * std::log1p(s / (k * k));
    case Type::Dcs: return s <= k ? s : k * (3.0 * s - k) / (s + k);
  }
  return s;
}

double RobustKernel::weight(double s) const {
  const double k = threshold_;
  switch (type_) {
    case Type::None: return 1.0;
    case Type::Huber: return s <= k * k ? 1.0 : k / std::sqrt(s);
    case Type::Cauchy: return 1.0 / (1.0 + s / (k * k));
    case Type::Dcs: {
      const double scale = std::min(1.0, 2.0 * k / (k + s));
      return scale * scale;
    }
  }
  return 1.0;
}

}  // namespace gss::graph
