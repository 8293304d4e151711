#include "gss/io/geojson_writer.h"

#include <cstdio>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/io/local_frame.h"

namespace gss::io {

void GeoJsonWriter::appendHeader(const SolutionMeta& /*meta*/, std::string& out) {
  out += "{\"type\":\"FeatureCollection\",\"features\":[\n";
}

bool GeoJsonWriter::appendRecord(const PosRecord& r, std::string& out) {
  const gnss::Geodetic g = gnss::ecefToGeodetic(r.position_m);
  const Eigen::Matrix3d C = enuCovarianceAt(r.position_m, r.covariance_m2);
  char coord[96];
  std::snprintf(coord, sizeof coord, "[%.9f,%.9f,%.4f]", g.lon_rad * gnss::kRadToDeg, g.lat_rad * gnss::kRadToDeg,
                g.height_m);
  const WeekTow wt = roundedWeekTow(r.time, 3);
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "%s{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\",\"coordinates\":%s},\"properties\":{"
                "\"time\":\"%s\",\"gps_week\":%d,\"tow_s\":%.3f,\"q\":%d,\"quality\":\"%s\",\"ns\":%d,"
                "\"sde_m\":%.4f,\"sdn_m\":%.4f,\"sdu_m\":%.4f,\"ratio\":%.1f}}",
                points_ ? ",\n" : "", coord, utcIso8601Text(r.time, 3).text, wt.week, wt.tow_s, int(r.quality),
                toString(r.quality), r.numSatellites, sigmaOf(C(0, 0)), sigmaOf(C(1, 1)), sigmaOf(C(2, 2)), r.ratio);
  out += buf;
  if (points_) track_ += ',';
  track_ += coord;
  ++points_;
  return true;
}

void GeoJsonWriter::appendFooter(std::string& out) {
  if (points_ >= 2) {
    out += ",\n{\"type\":\"Feature\",\"geometry\":{\"type\":\"LineString\",\"coordinates\":[" + track_ +
           "]},\"properties\":{\"name\":\"track\",\"epochs\":" + std::to_string(points_) + "}}";
  }
  out += "\n]}\n";
}

}  // namespace gss::io
