#include "gss/io/pos_writer.h"

#include <cmath>
#include <cstdio>

#include "gss/io/local_frame.h"

namespace gss::io {

namespace {
void appendf(std::string& out, const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  out += buf;
}
}  // namespace

std::string posColumnCaption() {
  // The time caption is as wide as the "wwww ssssss.sss" field; numbers are right-aligned below.
  return "%  GPST         "
         "     x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)"
         "  sdzx(m) age(s)  ratio";
}

void appendPosWeekTow(const gnss::GpsTime& t, std::string& out) {
  const WeekTow w = roundedWeekTow(t, 3);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%4d %10.3f", w.week, w.tow_s);
  out += buf;
}

void appendPosHeader(const PosHeader& h, const char* legend, const std::string& caption, std::string& out) {
  out += "% program   : " + h.program + "\n";
  for (const std::string& f : h.inputFiles) out += "% inp file  : " + f + "\n";
  out += "% pos mode  : " + h.mode + "\n";
  for (const std::string& o : h.options) out += "% " + o + "\n";
  out += "%\n";
  out += legend;
  out += "\n" + caption + "\n";
}

bool formatPosRecord(const PosRecord& r, std::string& line) {
  const Eigen::Matrix3d& C = r.covariance_m2;
  if (!r.position_m.allFinite() || !C.allFinite() || !std::isfinite(r.age_s) || !std::isfinite(r.ratio)) return false;
  line.clear();
  appendPosWeekTow(r.time, line);
  for (int i = 0; i < 3; ++i) appendf(line, " %14.4f", r.position_m[i]);
  char buf[32];
  std::snprintf(buf, sizeof buf, " %3d %3d", int(r.quality), r.numSatellites);
  line += buf;
  for (int i = 0; i < 3; ++i) appendf(line, " %8.4f", sigmaOf(C(i, i)));
  appendf(line, " %8.4f", signedSqrt(C(0, 1)));
  appendf(line, " %8.4f", signedSqrt(C(1, 2)));
  appendf(line, " %8.4f", signedSqrt(C(2, 0)));
  appendf(line, " %6.2f", r.age_s);
  appendf(line, " %6.1f", r.ratio);
  return true;
}

void PosWriter::appendHeader(const SolutionMeta& meta, std::string& out) {
  appendPosHeader(meta, "% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)",
                  posColumnCaption(), out);
}

bool PosWriter::appendRecord(const PosRecord& r, std::string& out) {
  std::string& line = out;
  if (!formatPosRecord(r, line)) return false;
  line += '\n';
  return true;
}

}  // namespace gss::io
