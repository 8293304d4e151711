#include "gss/io/pos_llh_writer.h"

#include <cstdio>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/io/local_frame.h"
#include "gss/io/pos_writer.h"

namespace gss::io {

std::string posLlhColumnCaption() {
  // "%  GPST" spans the 15 characters of "wwww ssssss.sss"; every caption is right-aligned to its column.
  char buf[200];
  std::snprintf(buf, sizeof buf, "%-15s %14s %14s %10s %3s %3s %8s %8s %8s %8s %8s %8s %6s %6s", "%  GPST",
                "latitude(deg)", "longitude(deg)", "height(m)", "Q", "ns", "sdn(m)", "sde(m)", "sdu(m)", "sdne(m)",
                "sdeu(m)", "sdun(m)", "age(s)", "ratio");
  return buf;
}

bool formatPosLlhRecord(const PosRecord& r, std::string& line) {
  line.clear();
  if (!isWritableRecord(r)) return false;
  const gnss::Geodetic g = gnss::ecefToGeodetic(r.position_m);
  const Eigen::Matrix3d C = enuCovarianceAt(r.position_m, r.covariance_m2);  // e, n, u
  appendPosWeekTow(r.time, line);
  char buf[200];
  std::snprintf(buf, sizeof buf, " %14.9f %14.9f %10.4f %3d %3d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.2f %6.1f",
                g.lat_rad * gnss::kRadToDeg, g.lon_rad * gnss::kRadToDeg, g.height_m, int(r.quality), r.numSatellites,
                sigmaOf(C(1, 1)), sigmaOf(C(0, 0)), sigmaOf(C(2, 2)), signedSqrt(C(1, 0)), signedSqrt(C(0, 2)),
                signedSqrt(C(2, 1)), r.age_s, r.ratio);
  line += buf;
  return true;
}

void PosLlhWriter::appendHeader(const SolutionMeta& meta, std::string& out) {
  appendPosHeader(meta,
                  "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)",
                  posLlhColumnCaption(), out);
}

bool PosLlhWriter::appendRecord(const PosRecord& r, std::string& out) {
  if (!formatPosLlhRecord(r, out)) return false;
  out += '\n';
  return true;
}

}  // namespace gss::io
