// The rolling MeasurementStore of the streaming gss-window: epochs appended one by one and dropped
// behind a horizon keep their session indices and records, the store holds a bounded number of
// epochs, and its vectors stop growing once the horizon is reached (no per-epoch reallocation).
#include <gtest/gtest.h>

#include "gss/rtk/measurement_store.h"
#include "synthetic_session.h"

namespace gss::rtk {
namespace {

using test::SyntheticSession;

TEST(RollingStore, KeepsSessionIndicesAndABoundedSpan) {
  SyntheticSession s = SyntheticSession::standard();
  // A varying number of satellites per epoch (the hole of satellite 5), so records shift unevenly.
  s.build(1000, [](int e, int i) { return !(i == 5 && e % 7 < 3); });
  MeasurementStore r;
  r.basePosition_m = s.store.basePosition_m;
  const std::size_t horizon = 20;
  std::size_t maxHeld = 0, epochCapacity = 0, satCapacity = 0;
  for (std::size_t e = 0; e < s.store.size(); ++e) {
    r.append(s.store.epoch(e), s.store.begin(e), s.store.end(e));
    if (e >= horizon) r.dropBefore(e + 1 - horizon);
    ASSERT_EQ(r.size(), e + 1);
    maxHeld = std::max(maxHeld, r.epochs.size());
    // Every epoch of the horizon still reads its own records, by its session index.
    for (std::size_t k = e + 1 - std::min(e + 1, horizon); k <= e; ++k) {
      ASSERT_GE(k, r.firstEpoch());
      ASSERT_EQ(r.epoch(k).time - s.store.epoch(k).time, 0.0) << k;
      ASSERT_EQ(r.end(k) - r.begin(k), s.store.end(k) - s.store.begin(k)) << k;
      for (std::size_t i = 0; i < std::size_t(r.end(k) - r.begin(k)); ++i) {
        ASSERT_EQ(r.begin(k)[i].sat, s.store.begin(k)[i].sat);
        ASSERT_EQ(r.begin(k)[i].slot[1].roverPhase_cyc, s.store.begin(k)[i].slot[1].roverPhase_cyc);
      }
    }
    if (e == 500) {
      epochCapacity = r.epochs.capacity();
      satCapacity = r.sats.capacity();
    }
  }
  // At most twice the horizon plus the minimum compaction, whatever the session's length.
  EXPECT_LE(maxHeld, 2 * horizon + 64);
  EXPECT_GT(r.firstEpoch(), 900u);
  EXPECT_EQ(r.epochs.capacity(), epochCapacity);
  EXPECT_EQ(r.sats.capacity(), satCapacity);
}

TEST(RollingStore, DroppingNothingOrBeyondTheEndIsSafe) {
  SyntheticSession s = SyntheticSession::standard();
  s.build(200, [](int, int) { return true; });
  MeasurementStore r;
  for (std::size_t e = 0; e < s.store.size(); ++e) r.append(s.store.epoch(e), s.store.begin(e), s.store.end(e));
  r.dropBefore(0);
  EXPECT_EQ(r.epochs.size(), 200u);
  r.dropBefore(10);  // fewer than the minimum compaction: kept for now
  EXPECT_EQ(r.firstEpoch(), 0u);
  r.dropBefore(1000);
  EXPECT_EQ(r.firstEpoch(), 200u);
  EXPECT_EQ(r.size(), 200u);
  EXPECT_TRUE(r.sats.empty());
  r.append(s.store.epoch(0), s.store.begin(0), s.store.end(0));
  EXPECT_EQ(r.size(), 201u);
  EXPECT_EQ(r.end(200) - r.begin(200), s.store.end(0) - s.store.begin(0));
}

}  // namespace
}  // namespace gss::rtk
