// The street-canyon mask turns with the rover's heading; reflections follow the mirror geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "gss/gnss/constants.h"
#include "gss/sim/urban_canyon.h"

using namespace gss;
using gnss::kDegToRad;

namespace {
sim::CanyonSettings solidStreet() {
  sim::CanyonSettings s;
  s.setbackMin_m = s.setbackMax_m = 10;
  s.heightMin_m = s.heightMax_m = 21.6;  // 20 m above a 1.6 m antenna
  s.gapFraction = 0;
  s.nlosTrackProbability = 0;
  return s;
}
}  // namespace

TEST(SimCanyon, MaskFollowsHeading) {
  const sim::StreetCanyon c(solidStreet(), 1, 1);
  const double az = 90 * kDegToRad, el = 40 * kDegToRad;  // east, 40 deg: needs atan(20/10) = 63.4 deg across
  // Street north-south: the eastern satellite looks straight at the facade -> blocked.
  EXPECT_EQ(c.path(az, el, 0.0, 0, 1).kind, sim::LineOfSight::Blocked);
  EXPECT_EQ(c.path(az, el, gnss::kPi, 0, 1).kind, sim::LineOfSight::Blocked);
  // The rover turns east (street east-west): the satellite is along the street -> clear.
  EXPECT_EQ(c.path(az, el, 90 * kDegToRad, 0, 1).kind, sim::LineOfSight::Clear);
  EXPECT_EQ(c.path(az, el, 270 * kDegToRad, 0, 1).kind, sim::LineOfSight::Clear);
  // Across the street the roof is at atan(20 / 10) = 63.43 deg.
  EXPECT_EQ(c.path(az, 63.0 * kDegToRad, 0.0, 0, 1).kind, sim::LineOfSight::Blocked);
  EXPECT_EQ(c.path(az, 63.9 * kDegToRad, 0.0, 0, 1).kind, sim::LineOfSight::Clear);
  // At 30 deg off the street axis the facade is 10 / sin 30 = 20 m away: roof at atan(1) = 45 deg.
  EXPECT_EQ(c.path(30 * kDegToRad, 44.5 * kDegToRad, 0.0, 0, 1).kind, sim::LineOfSight::Blocked);
  EXPECT_EQ(c.path(30 * kDegToRad, 45.5 * kDegToRad, 0.0, 0, 1).kind, sim::LineOfSight::Clear);
}

TEST(SimCanyon, GapsLetSatellitesThroughAndReflectionsHaveMirrorExcessPath) {
  sim::CanyonSettings s = solidStreet();
  s.nlosTrackProbability = 1;
  s.heightMin_m = s.heightMax_m = 60;  // tall opposite facade: reflection point always on a wall
  const sim::StreetCanyon c(s, 1, 1);
  const double az = 90 * kDegToRad, el = 30 * kDegToRad;
  const sim::SignalPath p = c.path(az, el, 0.0, 0, 5);
  // The image ray must clear a 58.4 m roof 30 m away (tan 30 * 30 = 17 m): no reflection.
  EXPECT_EQ(p.kind, sim::LineOfSight::Blocked);
  s.heightMin_m = s.heightMax_m = 21.6;
  const sim::StreetCanyon c2(s, 1, 1);
  // el 40 deg: image ray rises tan(40) * 30 = 25.2 m > 20 m over the blocking roof; the
  // reflection point on the west facade is at 1.6 + tan(40) * 10 = 10 m < 21.6 m.
  const sim::SignalPath q = c2.path(az, 40 * kDegToRad, 0.0, 0, 5);
  ASSERT_EQ(q.kind, sim::LineOfSight::Reflected);
  EXPECT_NEAR(q.extraPath_m, 2 * 10 * std::cos(40 * kDegToRad), 1e-9);
  // Gaps: with every block a gap nothing is blocked.
  s.gapFraction = 1;
  const sim::StreetCanyon open(s, 1, 1);
  EXPECT_EQ(open.path(az, 10 * kDegToRad, 0.0, 0, 5).kind, sim::LineOfSight::Clear);
}

TEST(SimCanyon, ScheduleCoversTheRequestedFraction) {
  sim::CanyonSettings s;
  s.fraction = 0.6;
  s.meanWindow_s = 30;
  sim::CanyonSchedule sched(s, 3);
  int in = 0, windows = 0;
  uint64_t last = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    if (sched.inCanyon(i)) {
      ++in;
      if (sched.windowId() != last) ++windows, last = sched.windowId();
    }
  }
  EXPECT_NEAR(double(in) / n, 0.6, 0.05);
  EXPECT_NEAR(double(in) / windows, 30.0, 4.0);  // mean window length
  sim::CanyonSchedule never(sim::CanyonSettings{}, 3);
  EXPECT_FALSE(never.inCanyon(10));
}
