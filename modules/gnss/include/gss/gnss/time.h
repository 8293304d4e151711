#pragma once
/** @file time.h
 *  GNSS time. `GpsTime` counts GPS seconds since 1980-01-06 00:00:00 GPST as an integer plus a
 *  fraction in [0,1): a 24 h file at 100 Hz keeps sub-nanosecond resolution (a plain double of
 *  seconds-since-1980 keeps only ~0.1 us). Calendar conversions, the GPS-UTC leap-second table, and
 *  the BeiDou and GLONASS time offsets live here too. */
#include <cstdint>
#include <string>

namespace gss::gnss {

/** Broken-down calendar time (proleptic Gregorian), seconds may carry a fraction. */
struct CalendarTime {
  int year = 1980, month = 1, day = 6, hour = 0, minute = 0;
  double second = 0.0;
};

/** Time systems that RINEX names in TIME OF FIRST OBS and in navigation records. */
enum class TimeSystem : uint8_t { GPS, GLO, GAL, BDT, QZS, IRN, UTC };
/** "GPS", "GLO", ... ; parse returns false for an unknown code. */
const char* toString(TimeSystem ts);
bool parseTimeSystem(const std::string& code, TimeSystem& out);

/** A GPS time instant: whole seconds since the GPS epoch plus a fraction in [0,1). */
class GpsTime {
 public:
  constexpr GpsTime() = default;
  /** From whole seconds and a fraction (normalised so that 0 <= fraction < 1). */
  static GpsTime fromSeconds(int64_t wholeSeconds, double fraction = 0.0);
  static GpsTime fromWeekTow(int week, double tow_s);
  /** Calendar date and time read in GPS time scale (no leap seconds applied). */
  static GpsTime fromCalendar(const CalendarTime& c);

  int64_t wholeSeconds() const { return sec_; }
  double fraction() const { return frac_; }
  int week() const;
  double tow_s() const;  ///< time of week [s], in [0, 604800)
  CalendarTime toCalendar() const;
  /** Seconds since the GPS epoch as a double (loses sub-microsecond digits: for display/keys only). */
  double toSecondsDouble() const { return double(sec_) + frac_; }

  GpsTime& operator+=(double dt_s);
  GpsTime& operator-=(double dt_s) { return *this += -dt_s; }
  friend GpsTime operator+(GpsTime t, double dt_s) { return t += dt_s; }
  friend GpsTime operator-(GpsTime t, double dt_s) { return t += -dt_s; }
  /** Difference in seconds, exact to the double's resolution of the difference itself. */
  friend double operator-(const GpsTime& a, const GpsTime& b) { return double(a.sec_ - b.sec_) + (a.frac_ - b.frac_); }
  friend bool operator==(const GpsTime& a, const GpsTime& b) { return a.sec_ == b.sec_ && a.frac_ == b.frac_; }
  friend bool operator!=(const GpsTime& a, const GpsTime& b) { return !(a == b); }
  friend bool operator<(const GpsTime& a, const GpsTime& b) { return a.sec_ < b.sec_ || (a.sec_ == b.sec_ && a.frac_ < b.frac_); }
  friend bool operator>(const GpsTime& a, const GpsTime& b) { return b < a; }
  friend bool operator<=(const GpsTime& a, const GpsTime& b) { return !(b < a); }
  friend bool operator>=(const GpsTime& a, const GpsTime& b) { return !(a < b); }

  /** "YYYY/MM/DD hh:mm:ss.sss" (GPST), `decimals` digits of seconds. */
  std::string toString(int decimals = 3) const;

 private:
  int64_t sec_ = 0;
  double frac_ = 0.0;
};

constexpr int kSecondsPerWeek = 604800;
constexpr int kBdtGpsWeekOffset = 1356;  ///< BDT week 0 starts at GPS week 1356
constexpr double kBdtMinusGpst_s = -14.0; ///< BDT = GPST - 14 s
constexpr double kGlonassMinusUtc_s = 10800.0; ///< GLONASS time = UTC(SU) + 3 h

/** GPS - UTC [s] (leap seconds) at a GPS instant, from the built-in table (1980..2017, 18 s since 2017). */
int gpsMinusUtc_s(const GpsTime& gpst);
/** GPS - UTC [s] at a UTC calendar instant. */
int gpsMinusUtcAtUtc_s(const CalendarTime& utc);

GpsTime utcToGpst(const CalendarTime& utc);
CalendarTime gpstToUtc(const GpsTime& gpst);
/** BeiDou time (week, sow) <-> GPST. */
GpsTime bdtToGpst(int bdtWeek, double sow_s);
void gpstToBdt(const GpsTime& t, int& bdtWeek, double& sow_s);
/** GLONASS time (UTC(SU)+3h) calendar -> GPST, and back. */
GpsTime glonassToGpst(const CalendarTime& glot);
CalendarTime gpstToGlonass(const GpsTime& t);
/** A calendar time tag stated in time system `ts` converted to GPST (GAL and QZS equal GPST;
 *  BDT is GPST - 14 s; GLO and UTC use the leap-second table). */
GpsTime toGpst(const CalendarTime& c, TimeSystem ts);

/** Days since 1970-01-01 of a Gregorian date (negative before 1970). */
int64_t daysFromCivil(int year, int month, int day);
void civilFromDays(int64_t days, int& year, int& month, int& day);
/** Day of year (1..366). */
int dayOfYear(int year, int month, int day);

}  // namespace gss::gnss
