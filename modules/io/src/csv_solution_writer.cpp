#include "gss/io/csv_solution_writer.h"

#include <cstdio>
#include <stdexcept>

#include "gss/gnss/constants.h"

namespace gss::io {

const char* csvSolutionCaption() {
  return "gps_week,tow_s,utc,lat_deg,lon_deg,height_m,east_m,north_m,up_m,sde_m,sdn_m,sdu_m,q,ns,ratio";
}

std::string originComment(const LocalFrame& frame, const std::string& source) {
  const gnss::Geodetic& g = frame.originGeodetic();
  const Eigen::Vector3d& o = frame.originEcef_m();
  char buf[320];
  std::snprintf(buf, sizeof buf, "# origin: lat_deg=%.9f lon_deg=%.9f height_m=%.4f ecef_m=%.4f,%.4f,%.4f (%s)",
                g.lat_rad * gnss::kRadToDeg, g.lon_rad * gnss::kRadToDeg, g.height_m, o.x(), o.y(), o.z(),
                source.empty() ? "given" : source.c_str());
  return buf;
}

void CsvSolutionWriter::appendHeader(const SolutionMeta& meta, std::string& out) {
  if (!meta.origin_ecef_m) throw std::invalid_argument("CSV output " + path() + " needs an origin");
  frame_.emplace(*meta.origin_ecef_m);
  out += "# " + meta.program + " solution, mode " + meta.mode + "\n";
  out += originComment(*frame_, meta.originSource) + "\n";
  out += "# utc: GPST minus leap seconds; lat/lon WGS-84, height ellipsoidal; east/north/up and sde/sdn/sdu in the local "
         "tangent frame at the origin; q: 1 fix, 2 float, 4 dgps, 5 single\n";
  out += csvSolutionCaption();
  out += '\n';
}

bool CsvSolutionWriter::appendRecord(const PosRecord& r, std::string& out) {
  if (!frame_) return false;
  const gnss::Geodetic g = gnss::ecefToGeodetic(r.position_m);
  const Eigen::Vector3d enu = frame_->toEnu(r.position_m);
  const Eigen::Matrix3d C = frame_->toEnuCovariance(r.covariance_m2);
  const WeekTow wt = roundedWeekTow(r.time, 3);
  char buf[320];
  std::snprintf(buf, sizeof buf, "%d,%.3f,%s,%.9f,%.9f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d,%.1f\n", wt.week,
                wt.tow_s, utcIso8601Text(r.time, 3).text, g.lat_rad * gnss::kRadToDeg, g.lon_rad * gnss::kRadToDeg,
                g.height_m, printable(enu.x(), 4), printable(enu.y(), 4), printable(enu.z(), 4), sigmaOf(C(0, 0)), sigmaOf(C(1, 1)), sigmaOf(C(2, 2)),
                int(r.quality), r.numSatellites, r.ratio);
  out += buf;
  return true;
}

}  // namespace gss::io
