#include "gss/io/nmea_reader.h"

#include <cmath>
#include <cstdlib>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/io/local_frame.h"
#include "gss/io/nmea.h"

namespace gss::io {

namespace {

constexpr double kHalfDay_s = 43200.0;

bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(v);
}

/** "hhmmss.sss" -> seconds of the day. */
bool parseTimeOfDay(const std::string& s, double& tod_s) {
  double hh, mm, ss;
  if (s.size() < 6 || !parseNumber(s.substr(0, 2), hh) || !parseNumber(s.substr(2, 2), mm) ||
      !parseNumber(s.substr(4), ss) || hh > 23 || mm > 59 || ss < 0 || ss >= 61)
    return false;
  tod_s = hh * 3600 + mm * 60 + ss;
  return true;
}

/** "ddmm.mmmm" / "dddmm.mmmm" with its hemisphere letter -> signed degrees. */
bool parseAngle(const std::string& value, const std::string& hemisphere, double limit_deg, double& deg) {
  double v;
  if (!parseNumber(value, v) || v < 0) return false;
  const double d = std::floor(v / 100.0), m = v - 100.0 * d;
  if (m >= 60.0) return false;
  deg = d + m / 60.0;
  if (deg > limit_deg) return false;
  if (hemisphere == "S" || hemisphere == "W") deg = -deg;
  else if (hemisphere != "N" && hemisphere != "E") return false;
  return true;
}

/** The UTC day and time-of-day bookkeeping of the module comment (day numbers from 1970-01-01). */
class UtcDayTracker {
 public:
  explicit UtcDayTracker(const std::optional<gnss::GpsTime>& hint) {
    if (!hint) return;
    const gnss::CalendarTime c = utcCalendar(*hint, 3);
    hasHint_ = true;
    hintDay_ = gnss::daysFromCivil(c.year, c.month, c.day);
    hintTod_s_ = c.hour * 3600.0 + c.minute * 60.0 + c.second;
  }
  void setDate(int year, int month, int day, double tod_s) {
    hasDay_ = true;
    day_ = gnss::daysFromCivil(year, month, day);
    lastTod_s_ = tod_s;
  }
  /** Day number for a GGA time of day; false when no date is known at all. */
  bool dayOf(double tod_s, int64_t& day) {
    if (!hasDay_) {
      if (!hasHint_) return false;
      hasDay_ = true;
      day_ = hintDay_ + (tod_s - hintTod_s_ > kHalfDay_s ? -1 : hintTod_s_ - tod_s > kHalfDay_s ? 1 : 0);
    } else if (tod_s < lastTod_s_ - kHalfDay_s) {
      ++day_;  // past midnight
    }
    lastTod_s_ = tod_s;
    day = day_;
    return true;
  }

 private:
  bool hasDay_ = false, hasHint_ = false;
  int64_t day_ = 0, hintDay_ = 0;
  double lastTod_s_ = 0, hintTod_s_ = 0;
};

gnss::GpsTime utcToGpst(int64_t day, double tod_s) {
  gnss::CalendarTime c;
  gnss::civilFromDays(day, c.year, c.month, c.day);
  c.hour = int(tod_s / 3600.0);
  c.minute = int((tod_s - c.hour * 3600.0) / 60.0);
  c.second = tod_s - c.hour * 3600.0 - c.minute * 60.0;
  return gnss::utcToGpst(c);
}

bool isSentence(const std::vector<std::string>& f, const char* type) {
  return f[0].size() == 5 && f[0].compare(2, 3, type) == 0;
}

}  // namespace

std::vector<NmeaFix> readNmea(gnss::LineReader& in, const std::optional<gnss::GpsTime>& dateHint,
                              gnss::WarningCounter& warnings) {
  std::vector<NmeaFix> fixes;
  UtcDayTracker days(dateHint);
  std::string line;
  std::vector<std::string> f;
  const auto where = [&] { return in.fileName() + ":" + std::to_string(in.lineNumber()); };
  while (in.getLine(line)) {
    if (line.find_first_not_of(" \t\r\n") == std::string::npos) continue;
    bool checksumOk = true;
    if (!nmea::splitSentence(line, f, checksumOk)) {
      warnings.add("NMEA: line that is not a sentence", where());
      continue;
    }
    if (!checksumOk) {
      warnings.add("NMEA: bad checksum", where());
      continue;
    }
    double tod_s = 0;
    if (isSentence(f, "RMC") || isSentence(f, "ZDA")) {
      const bool rmc = isSentence(f, "RMC");
      double d = 0, m = 0, y = 0;
      bool ok = f.size() > (rmc ? 9u : 4u) && parseTimeOfDay(f[1], tod_s);
      if (ok && rmc) {
        ok = f[9].size() == 6 && parseNumber(f[9].substr(0, 2), d) && parseNumber(f[9].substr(2, 2), m) &&
             parseNumber(f[9].substr(4, 2), y);
        y += y < 80 ? 2000 : 1900;  // two-digit year: 1980..2079
      } else if (ok) {
        ok = parseNumber(f[2], d) && parseNumber(f[3], m) && parseNumber(f[4], y);
      }
      if (ok && d >= 1 && d <= 31 && m >= 1 && m <= 12 && y >= 1980) days.setDate(int(y), int(m), int(d), tod_s);
      else warnings.add("NMEA: unreadable date sentence", where());
      continue;
    }
    if (!isSentence(f, "GGA")) continue;  // other sentences carry nothing we need
    double lat = 0, lon = 0, quality = 0, ns = 0, alt = 0, sep = 0;
    if (f.size() < 12 || !parseTimeOfDay(f[1], tod_s) || !parseAngle(f[2], f[3], 90.0, lat) ||
        !parseAngle(f[4], f[5], 180.0, lon) || !parseNumber(f[6], quality) || !parseNumber(f[9], alt) ||
        (!f[11].empty() && !parseNumber(f[11], sep))) {
      if (f.size() > 6 && f[6] == "0") warnings.add("NMEA: GGA with quality 0 (no fix) skipped", where());
      else warnings.add("NMEA: unreadable GGA", where());
      continue;
    }
    if (quality == 0) {
      warnings.add("NMEA: GGA with quality 0 (no fix) skipped", where());
      continue;
    }
    int64_t day = 0;
    if (!days.dayOf(tod_s, day))
      throw gnss::InputError(in.fileName(), in.lineNumber(), "GGA without a date: no RMC/ZDA sentence before it");
    if (!f[7].empty()) parseNumber(f[7], ns);
    NmeaFix fix;
    fix.time = utcToGpst(day, tod_s);
    fix.position_m = gnss::geodeticToEcef({lat * gnss::kDegToRad, lon * gnss::kDegToRad, alt + sep});
    fix.ggaQuality = int(quality);
    fix.numSatellites = int(ns);
    fixes.push_back(fix);
  }
  if (fixes.empty()) throw gnss::InputError(in.fileName(), in.lineNumber(), "no GGA position in the NMEA file");
  return fixes;
}

std::vector<NmeaFix> readNmeaFile(const std::string& path, const std::optional<gnss::GpsTime>& dateHint,
                                  gnss::WarningCounter& warnings) {
  gnss::FileLineReader in(path);
  return readNmea(in, dateHint, warnings);
}

bool looksLikeNmeaFile(const std::string& path) {
  gnss::FileLineReader in(path);
  std::string line;
  while (in.getLine(line)) {
    const std::size_t at = line.find_first_not_of(" \t\r\n");
    if (at != std::string::npos) return line[at] == '$';
  }
  return false;
}

}  // namespace gss::io
