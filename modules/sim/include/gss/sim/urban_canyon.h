#pragma once
/** @file urban_canyon.h
 *  Urban canyon model: when the rover is "in a canyon" (time windows from CanyonSchedule) it
 *  drives along a street whose axis is its own heading, between two rows of buildings set back
 *  `setback` metres left and right. Buildings are blocks of `buildingLength_m` along the street
 *  with heights drawn (by hash, so a building stays the same) in [heightMin, heightMax]; a
 *  fraction of blocks are gaps (height 0: side streets, car parks).
 *
 *  Geometry (satellite at azimuth az, elevation el; alpha = az - heading):
 *  - the line of sight meets the facade plane of the side it points to (right if sin alpha > 0)
 *    at horizontal distance D = d / |sin alpha|, at along-street offset d cos(alpha) / |sin alpha|;
 *  - it is blocked when tan(el) D < H - h_antenna for the building found there;
 *  - a blocked satellite may still arrive reflected by the opposite facade (specular, mirror
 *    image of the antenna 2 d' behind that facade): the reflection exists when the opposite
 *    building is tall enough at the reflection point and the image's ray clears the blocking
 *    building; the extra path is 2 d' |sin alpha| cos(el) (non-line-of-sight, NLOS).
 *  Satellites along the street axis stay visible, so the mask turns with the rover. */
#include <cstdint>

#include "gss/sim/random.h"

namespace gss::sim {

struct CanyonSettings {
  double fraction = 0.0;          ///< share of time inside canyons (0 never, 1 always)
  double meanWindow_s = 60;       ///< mean canyon window (exponential); open gaps scaled to `fraction`
  double setbackMin_m = 6, setbackMax_m = 12;   ///< antenna-to-facade distance per side and window
  double heightMin_m = 12, heightMax_m = 40;    ///< building heights
  double buildingLength_m = 25;   ///< block length along the street
  double gapFraction = 0.15;      ///< share of blocks that are gaps
  double antennaHeight_m = 1.6;
  double nlosTrackProbability = 0.5;  ///< a geometrically possible reflection is tracked with this probability
};

enum class LineOfSight : uint8_t { Clear, Reflected, Blocked };

struct SignalPath {
  LineOfSight kind = LineOfSight::Clear;
  double extraPath_m = 0;  ///< NLOS excess path (Reflected only)
};

/** Buildings of one canyon window. */
class StreetCanyon {
 public:
  StreetCanyon(const CanyonSettings& s, uint64_t seed, uint64_t windowId);
  /** Path of a satellite signal for the rover at `alongTrack_m` (distance driven in this window)
   *  heading `heading_rad`; `satKey` decides (by hash) whether a possible reflection is tracked. */
  SignalPath path(double az_rad, double el_rad, double heading_rad, double alongTrack_m, uint64_t satKey) const;
  /** Building height [m] at an along-street position on a side (+1 right, -1 left); 0 = gap. */
  double buildingHeight(int side, double alongTrack_m) const;
  double setback(int side) const { return side > 0 ? right_m_ : left_m_; }

 private:
  CanyonSettings s_;
  uint64_t seed_, window_;
  double left_m_, right_m_;
};

/** Alternating open / canyon windows with exponential lengths (canyon mean meanWindow_s, open
 *  mean meanWindow_s (1 - f) / f). Query with non-decreasing times. */
class CanyonSchedule {
 public:
  CanyonSchedule(const CanyonSettings& s, uint64_t seed);
  /** Whether t_s (seconds since the start) lies in a canyon window; the window's id changes at
   *  every new canyon window. */
  bool inCanyon(double t_s);
  uint64_t windowId() const { return windowId_; }

 private:
  CanyonSettings s_;
  RandomStream rng_;
  bool canyon_ = true;  // the first window (after the flip at t = 0) is open
  double windowEnd_s_ = 0;
  uint64_t windowId_ = 0;
};

}  // namespace gss::sim
