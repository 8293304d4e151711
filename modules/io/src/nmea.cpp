#include "gss/io/nmea.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gss/gnss/constants.h"
#include "gss/io/local_frame.h"

namespace gss::io::nmea {

unsigned checksum(const char* body, std::size_t n) {
  unsigned x = 0;
  for (std::size_t i = 0; i < n; ++i) x ^= static_cast<unsigned char>(body[i]);
  return x;
}

void appendSentence(const std::string& body, std::string& out) {
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", checksum(body.data(), body.size()));
  out += '$';
  out += body;
  out += tail;
}

int ggaQuality(SolutionQuality q) {
  switch (q) {
    case SolutionQuality::Fix: return 4;
    case SolutionQuality::Float: return 5;
    case SolutionQuality::Sbas:
    case SolutionQuality::Dgps: return 2;
    case SolutionQuality::Single: return 1;
    case SolutionQuality::Ppp: return 5;
    case SolutionQuality::None: break;
  }
  return 0;
}

namespace {
/** Degrees as "d...dmm.mmmmmmm" with `degreeDigits` digits of degrees; integer arithmetic on the
 *  rounded minutes (units of 1e-7') avoids printing 60.0000000'. */
void appendDegreesMinutes(double absDeg, int degreeDigits, std::string& out) {
  constexpr long long kUnitsPerMinute = 10000000LL;
  const long long units = std::llround(absDeg * 60.0 * double(kUnitsPerMinute));
  const long long deg = units / (60 * kUnitsPerMinute), rem = units % (60 * kUnitsPerMinute);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%0*lld%02lld.%07lld", degreeDigits, deg, rem / kUnitsPerMinute, rem % kUnitsPerMinute);
  out += buf;
}
}  // namespace

void appendLatitude(double lat_deg, std::string& out) {
  appendDegreesMinutes(std::fabs(lat_deg), 2, out);
  out += lat_deg < 0 ? ",S" : ",N";
}

void appendLongitude(double lon_deg, std::string& out) {
  appendDegreesMinutes(std::fabs(lon_deg), 3, out);
  out += lon_deg < 0 ? ",W" : ",E";
}

void appendTimeOfDay(const gnss::CalendarTime& utc, std::string& out) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02d%02d%06.3f", utc.hour, utc.minute, utc.second);
  out += buf;
}

ErrorEllipse errorEllipse(double cnn_m2, double cee_m2, double cne_m2) {
  const double mean = 0.5 * (cnn_m2 + cee_m2), half = 0.5 * (cnn_m2 - cee_m2);
  const double radius = std::hypot(half, cne_m2);
  ErrorEllipse e;
  e.semiMajor_m = sigmaOf(mean + radius);
  e.semiMinor_m = sigmaOf(mean - radius);
  double theta_deg = 0.5 * std::atan2(2.0 * cne_m2, cnn_m2 - cee_m2) * gnss::kRadToDeg;
  if (theta_deg < 0) theta_deg += 180.0;
  e.orientation_deg = theta_deg >= 180.0 ? theta_deg - 180.0 : theta_deg;
  return e;
}

namespace {
double degrees(double rad) { return rad * gnss::kRadToDeg; }
bool isRtk(SolutionQuality q) { return q == SolutionQuality::Fix || q == SolutionQuality::Float; }
}  // namespace

void ggaBody(const PosRecord& r, const gnss::Geodetic& g, const gnss::CalendarTime& utc, std::string& b) {
  b = "GPGGA,";
  appendTimeOfDay(utc, b);
  b += ',';
  appendLatitude(degrees(g.lat_rad), b);
  b += ',';
  appendLongitude(degrees(g.lon_rad), b);
  char buf[96];
  std::snprintf(buf, sizeof buf, ",%d,%02d,,%.4f,M,0.000,M,", ggaQuality(r.quality), r.numSatellites, g.height_m);
  b += buf;
  if (isRtk(r.quality)) {
    std::snprintf(buf, sizeof buf, "%.1f,0000", r.age_s);
    b += buf;
  } else {
    b += ',';
  }
}

void gstBody(const gnss::CalendarTime& utc, const Eigen::Matrix3d& C, std::string& b) {
  // C is east/north/up: Cnn = C(1,1), Cee = C(0,0), Cne = C(1,0).
  const ErrorEllipse e = errorEllipse(C(1, 1), C(0, 0), C(1, 0));
  b = "GPGST,";
  appendTimeOfDay(utc, b);
  char buf[128];
  std::snprintf(buf, sizeof buf, ",,%.4f,%.4f,%.1f,%.4f,%.4f,%.4f", e.semiMajor_m, e.semiMinor_m, e.orientation_deg,
                sigmaOf(C(1, 1)), sigmaOf(C(0, 0)), sigmaOf(C(2, 2)));
  b += buf;
}

void rmcBody(const PosRecord& r, const gnss::Geodetic& g, const gnss::CalendarTime& utc, std::string& b) {
  b = "GPRMC,";
  appendTimeOfDay(utc, b);
  b += ",A,";
  appendLatitude(degrees(g.lat_rad), b);
  b += ',';
  appendLongitude(degrees(g.lon_rad), b);
  const char mode = r.quality == SolutionQuality::Fix     ? 'R'
                    : r.quality == SolutionQuality::Float ? 'F'
                    : r.quality == SolutionQuality::Dgps || r.quality == SolutionQuality::Sbas ? 'D'
                                                                                               : 'A';
  char buf[64];
  std::snprintf(buf, sizeof buf, ",,,%02d%02d%02d,,,%c", utc.day, utc.month, utc.year % 100, mode);
  b += buf;
}

bool splitSentence(const std::string& line, std::vector<std::string>& fields, bool& checksumOk) {
  fields.clear();
  checksumOk = true;
  std::size_t begin = line.find('$');
  if (begin == std::string::npos) return false;
  ++begin;
  std::size_t end = line.find_last_not_of(" \t\r\n");
  if (end == std::string::npos || end < begin) return false;
  ++end;
  const std::size_t star = line.find('*', begin);
  if (star != std::string::npos && star < end) {
    const std::string hex = line.substr(star + 1, end - star - 1);
    char* stop = nullptr;
    const unsigned long given = std::strtoul(hex.c_str(), &stop, 16);
    checksumOk = hex.size() == 2 && *stop == '\0' && given == checksum(line.data() + begin, star - begin);
    end = star;
  }
  std::size_t at = begin;
  while (true) {
    const std::size_t comma = line.find(',', at);
    if (comma == std::string::npos || comma >= end) {
      fields.push_back(line.substr(at, end - at));
      break;
    }
    fields.push_back(line.substr(at, comma - at));
    at = comma + 1;
  }
  return !fields.empty() && fields[0].size() >= 3;
}

}  // namespace gss::io::nmea
