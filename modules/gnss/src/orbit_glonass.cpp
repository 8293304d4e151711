// GLONASS FDMA broadcast orbit: numerical integration of the PZ-90 equations of motion
// (GLONASS ICD 5.1, appendix A.3.1.2) from the broadcast state vector at tb.
#include <cmath>

#include "gss/gnss/constants.h"
#include "gss/gnss/orbit.h"

namespace gss::gnss {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/** Time derivative of (r, v) in the rotating PZ-90 frame: central term, J2, centrifugal and
 *  Coriolis terms, plus the broadcast luni-solar acceleration (held constant over the interval).
 *  dv/dt = -mu/r^3 r - 3/2 J2 mu ae^2 / r^5 [x(1-5z^2/r^2), y(1-5z^2/r^2), z(3-5z^2/r^2)]
 *          + w^2 [x, y, 0] + 2 w [vy, -vx, 0] + a_ls */
Vector6d derivative(const Vector6d& s, const Eigen::Vector3d& lunisolar_mps2) {
  const double x = s[0], y = s[1], z = s[2];
  const double r2 = x * x + y * y + z * z;
  const double r = std::sqrt(r2);
  const double mu = kGmGlonass, w = kOmegaEarthGlonass_radps;
  const double muR3 = mu / (r2 * r);
  const double j2Term = 1.5 * kGlonassJ2 * mu * kGlonassEarthRadius_m * kGlonassEarthRadius_m / (r2 * r2 * r);
  const double z2r2 = 5.0 * z * z / r2;
  Vector6d d;
  d[0] = s[3];
  d[1] = s[4];
  d[2] = s[5];
  d[3] = -muR3 * x - j2Term * x * (1.0 - z2r2) + w * w * x + 2.0 * w * s[4] + lunisolar_mps2.x();
  d[4] = -muR3 * y - j2Term * y * (1.0 - z2r2) + w * w * y - 2.0 * w * s[3] + lunisolar_mps2.y();
  d[5] = -muR3 * z - j2Term * z * (3.0 - z2r2) + lunisolar_mps2.z();
  return d;
}

void rungeKutta4Step(Vector6d& s, double h, const Eigen::Vector3d& acc) {
  const Vector6d k1 = derivative(s, acc);
  const Vector6d k2 = derivative(s + 0.5 * h * k1, acc);
  const Vector6d k3 = derivative(s + 0.5 * h * k2, acc);
  const Vector6d k4 = derivative(s + h * k3, acc);
  s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

SatelliteState glonassSatelliteState(const GlonassEphemeris& eph, const GpsTime& t) {
  constexpr double kMaxStep_s = 60.0;
  const double dt = t - eph.toe;
  Vector6d s;
  s << eph.pos_m, eph.vel_mps;
  // Equal steps no longer than 60 s. The store only asks within its 30 min window; the 7-day cap
  // bounds the work for arbitrary callers (and a NaN time integrates nothing).
  const double span = std::fabs(dt);
  const double capped = std::isfinite(span) ? std::fmin(span, 7.0 * 86400.0) : 0.0;
  const int steps = int(std::ceil(capped / kMaxStep_s));
  if (steps > 0) {
    const double h = (dt < 0 ? -capped : capped) / steps;
    for (int i = 0; i < steps; ++i) rungeKutta4Step(s, h, eph.acc_mps2);
  }
  SatelliteState out;
  out.pos_m = s.head<3>();
  out.vel_mps = s.tail<3>();
  out.clockBias_s = eph.tauN_s + eph.gammaN * dt;
  out.clockDrift_sps = eph.gammaN;
  return out;
}

}  // namespace gss::gnss
