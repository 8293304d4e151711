#include "gss/sim/urban_canyon.h"

#include <cmath>

namespace gss::sim {

StreetCanyon::StreetCanyon(const CanyonSettings& s, uint64_t seed, uint64_t windowId)
    : s_(s), seed_(seed), window_(windowId) {
  left_m_ = s.setbackMin_m + (s.setbackMax_m - s.setbackMin_m) * hashUniform(seed, windowId, 11);
  right_m_ = s.setbackMin_m + (s.setbackMax_m - s.setbackMin_m) * hashUniform(seed, windowId, 12);
}

double StreetCanyon::buildingHeight(int side, double alongTrack_m) const {
  const auto block = uint64_t(int64_t(std::floor(alongTrack_m / s_.buildingLength_m)) + (int64_t(1) << 40));
  const uint64_t key = block * 2 + (side > 0 ? 1 : 0);
  if (hashUniform(seed_ ^ 0xB1D6, window_, key, 1) < s_.gapFraction) return 0.0;
  return s_.heightMin_m + (s_.heightMax_m - s_.heightMin_m) * hashUniform(seed_ ^ 0xB1D6, window_, key, 2);
}

SignalPath StreetCanyon::path(double az_rad, double el_rad, double heading_rad, double alongTrack_m,
                              uint64_t satKey) const {
  SignalPath p;
  const double alpha = az_rad - heading_rad;
  const double sa = std::sin(alpha), ca = std::cos(alpha);
  if (std::fabs(sa) < 1e-6) return p;  // along the street axis
  const int side = sa > 0 ? 1 : -1;
  const double d = setback(side), dOpp = setback(-side);
  const double tanEl = std::tan(el_rad);
  const double horiz = d / std::fabs(sa);                // horizontal distance to the facade
  const double along = alongTrack_m + d * ca / std::fabs(sa);
  const double hBlock = buildingHeight(side, along);
  if (tanEl * horiz >= hBlock - s_.antennaHeight_m) return p;  // clears the roof (or a gap)
  p.kind = LineOfSight::Blocked;
  // Reflection on the opposite facade: the antenna's mirror image lies 2 dOpp behind that facade;
  // its ray to the satellite meets the facade dOpp/|sin a| away (reflection point),
  // height h_a + tan(el) dOpp/|sin a|; the image's ray must clear the blocking roof.
  const double reflAlong = alongTrack_m + dOpp * ca / std::fabs(sa);
  const double hRefl = s_.antennaHeight_m + tanEl * dOpp / std::fabs(sa);
  const double hOpp = buildingHeight(-side, reflAlong);
  const double imageHoriz = (2 * dOpp + d) / std::fabs(sa);
  const double imageAlong = alongTrack_m + (d + 2 * dOpp) * ca / std::fabs(sa);  // mirroring keeps the along coordinate
  const bool clears = tanEl * imageHoriz >= buildingHeight(side, imageAlong) - s_.antennaHeight_m;
  if (hOpp > hRefl && clears && hashUniform(seed_ ^ 0x4E105, window_, satKey) < s_.nlosTrackProbability) {
    p.kind = LineOfSight::Reflected;
    p.extraPath_m = 2.0 * dOpp * std::fabs(sa) * std::cos(el_rad);
  }
  return p;
}

CanyonSchedule::CanyonSchedule(const CanyonSettings& s, uint64_t seed) : s_(s), rng_(seed, 0xCA2) {}

bool CanyonSchedule::inCanyon(double t_s) {
  if (s_.fraction <= 0.0) return false;
  if (s_.fraction >= 1.0) return true;
  const double meanOpen = s_.meanWindow_s * (1.0 - s_.fraction) / s_.fraction;
  while (t_s >= windowEnd_s_) {
    canyon_ = !canyon_;
    if (canyon_) ++windowId_;
    windowEnd_s_ += std::max(2.0, rng_.exponential(canyon_ ? s_.meanWindow_s : meanOpen));
  }
  return canyon_;
}

}  // namespace gss::sim
