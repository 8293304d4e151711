#include "gss/sim/rinex_nav_writer.h"

#include <cstdio>
#include <stdexcept>

#include "gss/gnss/time.h"

namespace gss::sim {

namespace {

std::string fmt19(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%19.12E", v);
  return b;
}

std::string headerLine(const std::string& content, const char* label) {
  char b[128];
  std::snprintf(b, sizeof b, "%-60.60s%-20s\n", content.c_str(), label);
  return b;
}

std::string klobucharLine(const char* name, const std::array<double, 4>& c) {
  char b[96];
  std::snprintf(b, sizeof b, "%-4s %12.4E%12.4E%12.4E%12.4E", name, c[0], c[1], c[2], c[3]);
  return headerLine(b, "IONOSPHERIC CORR");
}

/** Seconds of the system's week and the week number of a GPST instant in a system time offset
 *  by `sysMinusGps_s` and `weekOffset` weeks (BDT: -14 s, 1356). */
void systemWeekTow(const gnss::GpsTime& t, double sysMinusGps_s, int weekOffset, int& week, double& tow_s) {
  const gnss::GpsTime ts = t + sysMinusGps_s;
  week = ts.week() - weekOffset;
  tow_s = ts.tow_s();
}

std::string orbitLine(double a, double b, double c, double d) {
  return "    " + fmt19(a) + fmt19(b) + fmt19(c) + fmt19(d) + "\n";
}

std::string keplerRecord(const gnss::KeplerEphemeris& k) {
  using gnss::GnssSystem;
  const bool bds = k.sat.sys == GnssSystem::BeiDou;
  const double sysMinusGps_s = bds ? gnss::kBdtMinusGpst_s : 0.0;
  const int weekOffset = bds ? gnss::kBdtGpsWeekOffset : 0;
  const gnss::CalendarTime c = (k.toc + sysMinusGps_s).toCalendar();
  char head[64];
  std::snprintf(head, sizeof head, "%s %04d %02d %02d %02d %02d %02d", k.sat.toString().c_str(), c.year, c.month,
                c.day, c.hour, c.minute, int(c.second + 0.5));
  std::string r = head + fmt19(k.af0_s) + fmt19(k.af1_sps) + fmt19(k.af2_sps2) + "\n";
  int week = 0;
  double toeSow = 0, txSow = 0;
  systemWeekTow(k.toe, sysMinusGps_s, weekOffset, week, toeSow);
  int txWeek = 0;
  systemWeekTow(k.transmissionTime, sysMinusGps_s, weekOffset, txWeek, txSow);
  txSow += double(txWeek - week) * gnss::kSecondsPerWeek;  // RINEX: transmission time of the toe week
  r += orbitLine(k.iode, k.crs_m, k.deltaN_radps, k.m0_rad);
  r += orbitLine(k.cuc_rad, k.e, k.cus_rad, k.sqrtA_sqrtm);
  r += orbitLine(toeSow, k.cic_rad, k.omega0_rad, k.cis_rad);
  r += orbitLine(k.i0_rad, k.crc_m, k.omega_rad, k.omegaDot_radps);
  switch (k.sat.sys) {
    case GnssSystem::Galileo:
      r += orbitLine(k.iDot_radps, double(k.dataSources), double(week), 0.0);
      r += orbitLine(k.accuracy_m, double(k.health), k.tgd_s[0], k.tgd_s[1]);
      r += orbitLine(txSow, 0.0, 0.0, 0.0);
      break;
    case GnssSystem::BeiDou:
      r += orbitLine(k.iDot_radps, 0.0, double(week), 0.0);
      r += orbitLine(k.accuracy_m, double(k.health), k.tgd_s[0], k.tgd_s[1]);
      r += orbitLine(txSow, k.iodc, 0.0, 0.0);
      break;
    default:  // GPS, QZSS LNAV
      r += orbitLine(k.iDot_radps, double(k.dataSources), double(week), 0.0);
      r += orbitLine(k.accuracy_m, double(k.health), k.tgd_s[0], k.iodc);
      r += orbitLine(txSow, k.fitInterval_h > 0 ? k.fitInterval_h : 4.0, 0.0, 0.0);
      break;
  }
  return r;
}

/** RINEX 3.04 table A10: epoch = toe in UTC, tk in seconds of the UTC week, state in km. */
std::string glonassRecord(const gnss::GlonassEphemeris& g) {
  const gnss::CalendarTime c = gnss::gpstToUtc(g.toe);
  char head[64];
  std::snprintf(head, sizeof head, "%s %04d %02d %02d %02d %02d %02d", g.sat.toString().c_str(), c.year, c.month,
                c.day, c.hour, c.minute, int(c.second + 0.5));
  const gnss::GpsTime frameUtc = g.frameTime - double(gnss::gpsMinusUtc_s(g.frameTime));  // UTC on the GPS grid
  std::string r = head + fmt19(g.tauN_s) + fmt19(g.gammaN) + fmt19(frameUtc.tow_s()) + "\n";
  const Eigen::Vector3d p = g.pos_m * 1e-3, v = g.vel_mps * 1e-3, a = g.acc_mps2 * 1e-3;
  r += orbitLine(p.x(), v.x(), a.x(), double(g.health));
  r += orbitLine(p.y(), v.y(), a.y(), double(g.frequencyChannel));
  r += orbitLine(p.z(), v.z(), a.z(), double(g.ageOfOperation_days));
  return r;
}

}  // namespace

void writeRinexNav(const std::string& path, const gnss::NavigationData& nav, const std::vector<std::string>& comments) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error("cannot create " + tmp);
  std::string h;
  h += headerLine("     3.04           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE");
  h += headerLine("gssrtk simulate     gssrtk", "PGM / RUN BY / DATE");
  for (const std::string& c : comments) h += headerLine(c, "COMMENT");
  if (nav.iono.hasGpsKlobuchar) {
    h += klobucharLine("GPSA", nav.iono.gpsAlpha);
    h += klobucharLine("GPSB", nav.iono.gpsBeta);
  }
  if (nav.iono.hasBeidouKlobuchar) {
    h += klobucharLine("BDSA", nav.iono.bdsAlpha);
    h += klobucharLine("BDSB", nav.iono.bdsBeta);
  }
  char b[16];
  std::snprintf(b, sizeof b, "%6d", nav.leapSeconds >= 0 ? nav.leapSeconds : 18);
  h += headerLine(b, "LEAP SECONDS");
  h += headerLine("", "END OF HEADER");
  bool ok = std::fputs(h.c_str(), f) >= 0;
  for (const gnss::KeplerEphemeris& k : nav.kepler) ok = ok && std::fputs(keplerRecord(k).c_str(), f) >= 0;
  for (const gnss::GlonassEphemeris& g : nav.glonass) ok = ok && std::fputs(glonassRecord(g).c_str(), f) >= 0;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path);
  }
}

}  // namespace gss::sim
