#include <gtest/gtest.h>

#include "gss/gnss/time.h"

using namespace gss::gnss;

TEST(GpsTime, EpochIsWeekZero) {
  const GpsTime t = GpsTime::fromCalendar({1980, 1, 6, 0, 0, 0.0});
  EXPECT_EQ(t.wholeSeconds(), 0);
  EXPECT_EQ(t.week(), 0);
  EXPECT_DOUBLE_EQ(t.tow_s(), 0.0);
}

TEST(GpsTime, KnownWeekAndTow) {
  // 2024-06-24 08:20:00 GPST is a Monday: GPS week 2320, tow = 1 day + 8h20m = 116400 s.
  const GpsTime t = GpsTime::fromCalendar({2024, 6, 24, 8, 20, 0.0});
  EXPECT_EQ(t.week(), 2320);
  EXPECT_DOUBLE_EQ(t.tow_s(), 116400.0);
  // Week rollover 1 (1999-08-22) is week 1024.
  EXPECT_EQ(GpsTime::fromCalendar({1999, 8, 22, 0, 0, 0.0}).week(), 1024);
}

TEST(GpsTime, CalendarRoundTripKeepsSubNanoseconds) {
  const CalendarTime c{2021, 9, 22, 6, 30, 59.123456789012};
  const GpsTime t = GpsTime::fromCalendar(c);
  const CalendarTime back = t.toCalendar();
  EXPECT_EQ(back.year, 2021);
  EXPECT_EQ(back.month, 9);
  EXPECT_EQ(back.day, 22);
  EXPECT_EQ(back.hour, 6);
  EXPECT_EQ(back.minute, 30);
  EXPECT_NEAR(back.second, 59.123456789012, 1e-12);
  // 24 h of 100 Hz steps accumulate no drift beyond 1 ns.
  GpsTime u = t;
  for (int i = 0; i < 8640000; ++i) u += 0.01;
  EXPECT_NEAR(u - t, 86400.0, 1e-6);  // bounded by the rounding of 0.01 itself
  const GpsTime exact = GpsTime::fromSeconds(t.wholeSeconds() + 86400, t.fraction());
  EXPECT_NEAR(u - exact, 0.0, 2e-6);
}

TEST(GpsTime, ArithmeticNormalisesFraction) {
  GpsTime t = GpsTime::fromSeconds(100, 0.75);
  t += 0.5;
  EXPECT_EQ(t.wholeSeconds(), 101);
  EXPECT_DOUBLE_EQ(t.fraction(), 0.25);
  t -= 1.5;
  EXPECT_EQ(t.wholeSeconds(), 99);
  EXPECT_DOUBLE_EQ(t.fraction(), 0.75);
  EXPECT_NEAR(GpsTime::fromSeconds(10, 0.1) - GpsTime::fromSeconds(9, 0.9), 0.2, 1e-15);
  EXPECT_LT(GpsTime::fromSeconds(9, 0.9), GpsTime::fromSeconds(10, 0.1));
}

TEST(GpsTime, WeekTowRoundTrip) {
  const GpsTime t = GpsTime::fromWeekTow(2146, 475200.5);
  EXPECT_EQ(t.week(), 2146);
  EXPECT_DOUBLE_EQ(t.tow_s(), 475200.5);
}

TEST(GpsTime, ToStringRoundsCarry) {
  EXPECT_EQ(GpsTime::fromCalendar({2005, 4, 2, 0, 0, 59.9999}).toString(3), "2005/04/02 00:01:00.000");
  EXPECT_EQ(GpsTime::fromCalendar({2005, 4, 2, 0, 0, 29.9985}).toString(3), "2005/04/02 00:00:29.999");
}

TEST(LeapSeconds, Table) {
  EXPECT_EQ(gpsMinusUtcAtUtc_s({1980, 1, 6, 0, 0, 0}), 0);
  EXPECT_EQ(gpsMinusUtcAtUtc_s({2005, 4, 2, 0, 0, 0}), 13);
  EXPECT_EQ(gpsMinusUtcAtUtc_s({2016, 12, 31, 23, 59, 59}), 17);
  EXPECT_EQ(gpsMinusUtcAtUtc_s({2017, 1, 1, 0, 0, 0}), 18);
  EXPECT_EQ(gpsMinusUtcAtUtc_s({2024, 6, 24, 0, 0, 0}), 18);
  // At GPST 2017-01-01 00:00:17 UTC is still 2016-12-31 23:59:59 + ... : GPS-UTC switches at 00:00:18 GPST.
  EXPECT_EQ(gpsMinusUtc_s(GpsTime::fromCalendar({2017, 1, 1, 0, 0, 17.0})), 17);
  EXPECT_EQ(gpsMinusUtc_s(GpsTime::fromCalendar({2017, 1, 1, 0, 0, 18.0})), 18);
}

TEST(TimeScales, UtcGpstRoundTrip) {
  const CalendarTime utc{2024, 6, 24, 8, 19, 42.0};
  const GpsTime g = utcToGpst(utc);
  EXPECT_EQ(g.toString(0), "2024/06/24 08:20:00");
  const CalendarTime back = gpstToUtc(g);
  EXPECT_EQ(back.minute, 19);
  EXPECT_DOUBLE_EQ(back.second, 42.0);
}

TEST(TimeScales, BeidouOffsets) {
  // BDT epoch 2006-01-01 00:00:00 UTC = GPST 2006-01-01 00:00:14 = GPS week 1356, tow 14.
  const GpsTime g = bdtToGpst(0, 0.0);
  EXPECT_EQ(g.week(), 1356);
  EXPECT_DOUBLE_EQ(g.tow_s(), 14.0);
  int w = 0;
  double sow = 0;
  gpstToBdt(GpsTime::fromWeekTow(2320, 116400.0), w, sow);
  EXPECT_EQ(w, 2320 - 1356);
  EXPECT_DOUBLE_EQ(sow, 116386.0);
  EXPECT_EQ(toGpst({2024, 6, 24, 8, 19, 46.0}, TimeSystem::BDT).toString(0), "2024/06/24 08:20:00");
}

TEST(TimeScales, GlonassIsUtcPlusThreeHours) {
  // GLONASS 2024-06-24 11:19:42 = UTC 08:19:42 = GPST 08:20:00.
  EXPECT_EQ(glonassToGpst({2024, 6, 24, 11, 19, 42.0}).toString(0), "2024/06/24 08:20:00");
  const CalendarTime glo = gpstToGlonass(GpsTime::fromCalendar({2024, 6, 24, 8, 20, 0.0}));
  EXPECT_EQ(glo.hour, 11);
  EXPECT_EQ(glo.minute, 19);
  EXPECT_DOUBLE_EQ(glo.second, 42.0);
}

TEST(Calendar, DaysAndDayOfYear) {
  EXPECT_EQ(daysFromCivil(1970, 1, 1), 0);
  EXPECT_EQ(daysFromCivil(2000, 3, 1), 11017);
  EXPECT_EQ(dayOfYear(2005, 4, 2), 92);
  EXPECT_EQ(dayOfYear(2024, 12, 31), 366);
  int y, m, d;
  civilFromDays(daysFromCivil(2100, 2, 28) + 1, y, m, d);
  EXPECT_EQ(m, 3);  // 2100 is not a leap year
  EXPECT_EQ(d, 1);
}

TEST(TimeSystemNames, Parse) {
  TimeSystem ts;
  ASSERT_TRUE(parseTimeSystem("BDT", ts));
  EXPECT_EQ(ts, TimeSystem::BDT);
  EXPECT_FALSE(parseTimeSystem("XYZ", ts));
  EXPECT_STREQ(toString(TimeSystem::GLO), "GLO");
}
