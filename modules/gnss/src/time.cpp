#include "gss/gnss/time.h"

#include <cmath>
#include <cstdio>

namespace gss::gnss {

namespace {
// 1980-01-06 as days since 1970-01-01.
constexpr int64_t kGpsEpochDays = 3657;

// Leap seconds: the UTC date from which GPS-UTC equals the value (IERS Bulletin C).
struct LeapEntry { int year, month, day, gpsMinusUtc; };
constexpr LeapEntry kLeapTable[] = {
    {2017, 1, 1, 18}, {2015, 7, 1, 17}, {2012, 7, 1, 16}, {2009, 1, 1, 15}, {2006, 1, 1, 14},
    {1999, 1, 1, 13}, {1997, 7, 1, 12}, {1996, 1, 1, 11}, {1994, 7, 1, 10}, {1993, 7, 1, 9},
    {1992, 7, 1, 8},  {1991, 1, 1, 7},  {1990, 1, 1, 6},  {1988, 1, 1, 5},  {1985, 7, 1, 4},
    {1983, 7, 1, 3},  {1982, 7, 1, 2},  {1981, 7, 1, 1},
};

int64_t utcSecondsSinceGpsEpoch(int year, int month, int day) { return (daysFromCivil(year, month, day) - kGpsEpochDays) * 86400; }
}  // namespace

const char* toString(TimeSystem ts) {
  switch (ts) {
    case TimeSystem::GPS: return "GPS";
    case TimeSystem::GLO: return "GLO";
    case TimeSystem::GAL: return "GAL";
    case TimeSystem::BDT: return "BDT";
    case TimeSystem::QZS: return "QZS";
    case TimeSystem::IRN: return "IRN";
    case TimeSystem::UTC: return "UTC";
  }
  return "GPS";
}

bool parseTimeSystem(const std::string& code, TimeSystem& out) {
  static const std::pair<const char*, TimeSystem> table[] = {{"GPS", TimeSystem::GPS}, {"GLO", TimeSystem::GLO},
                                                             {"GAL", TimeSystem::GAL}, {"BDT", TimeSystem::BDT},
                                                             {"QZS", TimeSystem::QZS}, {"IRN", TimeSystem::IRN},
                                                             {"UTC", TimeSystem::UTC}};
  for (const auto& [name, ts] : table)
    if (code == name) { out = ts; return true; }
  return false;
}

// Days from civil date via the era (400-year cycle) decomposition; exact for all int years.
int64_t daysFromCivil(int y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = unsigned(y - era * 400);
  const unsigned doy = (153 * unsigned(m + (m > 2 ? -3 : 9)) + 2) / 5 + unsigned(d) - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + int64_t(doe) - 719468;
}

void civilFromDays(int64_t z, int& year, int& month, int& day) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = unsigned(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t y = int64_t(yoe) + era * 400;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  day = int(doy - (153 * mp + 2) / 5 + 1);
  month = int(mp < 10 ? mp + 3 : mp - 9);
  year = int(y + (month <= 2));
}

int dayOfYear(int year, int month, int day) { return int(daysFromCivil(year, month, day) - daysFromCivil(year, 1, 1)) + 1; }

GpsTime GpsTime::fromSeconds(int64_t wholeSeconds, double fraction) {
  GpsTime t;
  const double fl = std::floor(fraction);
  t.sec_ = wholeSeconds + int64_t(fl);
  t.frac_ = fraction - fl;
  if (t.frac_ >= 1.0) {  // guards the rounding of fraction - floor(fraction) to 1.0
    t.sec_ += 1;
    t.frac_ = 0.0;
  }
  return t;
}

GpsTime GpsTime::fromWeekTow(int week, double tow_s) {
  const double whole = std::floor(tow_s);
  return fromSeconds(int64_t(week) * kSecondsPerWeek + int64_t(whole), tow_s - whole);
}

GpsTime GpsTime::fromCalendar(const CalendarTime& c) {
  const double whole = std::floor(c.second);
  const int64_t s = (daysFromCivil(c.year, c.month, c.day) - kGpsEpochDays) * 86400 + int64_t(c.hour) * 3600 +
                    int64_t(c.minute) * 60 + int64_t(whole);
  return fromSeconds(s, c.second - whole);
}

int GpsTime::week() const {
  int64_t w = sec_ / kSecondsPerWeek;
  if (sec_ < 0 && sec_ % kSecondsPerWeek != 0) --w;
  return int(w);
}

double GpsTime::tow_s() const { return double(sec_ - int64_t(week()) * kSecondsPerWeek) + frac_; }

CalendarTime GpsTime::toCalendar() const {
  int64_t days = sec_ / 86400;
  int64_t sod = sec_ % 86400;
  if (sod < 0) { sod += 86400; --days; }
  CalendarTime c;
  civilFromDays(days + kGpsEpochDays, c.year, c.month, c.day);
  c.hour = int(sod / 3600);
  c.minute = int((sod % 3600) / 60);
  c.second = double(sod % 60) + frac_;
  return c;
}

GpsTime& GpsTime::operator+=(double dt_s) {
  const double whole = std::floor(dt_s);
  *this = fromSeconds(sec_ + int64_t(whole), frac_ + (dt_s - whole));
  return *this;
}

std::string GpsTime::toString(int decimals) const {
  // Round once on the whole instant so that 59.9999 does not print as 60.000.
  const double scale = std::pow(10.0, decimals);
  const GpsTime r = fromSeconds(sec_, std::round(frac_ * scale) / scale);
  const CalendarTime c = r.toCalendar();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d/%02d/%02d %02d:%02d:%0*.*f", c.year, c.month, c.day, c.hour, c.minute,
                decimals > 0 ? decimals + 3 : 2, decimals, c.second);
  return buf;
}

int gpsMinusUtcAtUtc_s(const CalendarTime& utc) {
  const int64_t t = utcSecondsSinceGpsEpoch(utc.year, utc.month, utc.day);
  for (const auto& e : kLeapTable)
    if (t >= utcSecondsSinceGpsEpoch(e.year, e.month, e.day)) return e.gpsMinusUtc;
  return 0;
}

int gpsMinusUtc_s(const GpsTime& gpst) {
  for (const auto& e : kLeapTable)
    if (gpst.wholeSeconds() >= utcSecondsSinceGpsEpoch(e.year, e.month, e.day) + e.gpsMinusUtc) return e.gpsMinusUtc;
  return 0;
}

GpsTime utcToGpst(const CalendarTime& utc) { return GpsTime::fromCalendar(utc) + double(gpsMinusUtcAtUtc_s(utc)); }

CalendarTime gpstToUtc(const GpsTime& gpst) { return (gpst - double(gpsMinusUtc_s(gpst))).toCalendar(); }

GpsTime bdtToGpst(int bdtWeek, double sow_s) { return GpsTime::fromWeekTow(bdtWeek + kBdtGpsWeekOffset, sow_s) - kBdtMinusGpst_s; }

void gpstToBdt(const GpsTime& t, int& bdtWeek, double& sow_s) {
  const GpsTime b = t + kBdtMinusGpst_s;
  bdtWeek = b.week() - kBdtGpsWeekOffset;
  sow_s = b.tow_s();
}

GpsTime glonassToGpst(const CalendarTime& glot) {
  CalendarTime utc = (GpsTime::fromCalendar(glot) - kGlonassMinusUtc_s).toCalendar();
  return utcToGpst(utc);
}

CalendarTime gpstToGlonass(const GpsTime& t) { return (GpsTime::fromCalendar(gpstToUtc(t)) + kGlonassMinusUtc_s).toCalendar(); }

GpsTime toGpst(const CalendarTime& c, TimeSystem ts) {
  switch (ts) {
    case TimeSystem::GPS:
    case TimeSystem::GAL:
    case TimeSystem::QZS:
    case TimeSystem::IRN: return GpsTime::fromCalendar(c);
    case TimeSystem::BDT: return GpsTime::fromCalendar(c) - kBdtMinusGpst_s;
    case TimeSystem::GLO: return glonassToGpst(c);
    case TimeSystem::UTC: return utcToGpst(c);
  }
  return GpsTime::fromCalendar(c);
}

}  // namespace gss::gnss
