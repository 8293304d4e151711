#pragma once
/** @file csv_solution_writer.h
 *  Solution as CSV, one row per epoch, after '#' comment lines naming the program, the mode and the
 *  origin of the local frame (latitude, longitude, ellipsoidal height, ECEF, and how it was chosen):
 *    gps_week,tow_s,utc,lat_deg,lon_deg,height_m,east_m,north_m,up_m,sde_m,sdn_m,sdu_m,q,ns,ratio
 *    2320,116400.000,2024-06-24T08:19:42.000Z,35.123456789,136.987654321,61.2345,0.0000,100.0000,...
 *  utc: ISO 8601 from GPST minus the leap seconds of gnss::gpsMinusUtc_s; lat/lon WGS-84 degrees,
 *  height ellipsoidal; east/north/up: the solution in the local tangent frame at the origin, and
 *  sde/sdn/sdu the standard deviations of those three coordinates (covariance rotated into the same
 *  frame); q: RTKLIB quality (1 fix, 2 float, 5 single); ns: satellites; ratio: AR ratio. */
#include <optional>
#include <string>

#include "gss/io/local_frame.h"
#include "gss/io/solution_writer.h"

namespace gss::io {

/** The CSV column caption line (no newline). */
const char* csvSolutionCaption();
/** "# origin: lat_deg=... lon_deg=... height_m=... ecef_m=x,y,z (source)" (no newline). */
std::string originComment(const LocalFrame& frame, const std::string& source);

class CsvSolutionWriter final : public TextSolutionWriter {
 public:
  explicit CsvSolutionWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  /** Throws std::invalid_argument when meta has no origin. */
  void appendHeader(const SolutionMeta& meta, std::string& out) override;
  bool appendRecord(const PosRecord& r, std::string& out) override;

 private:
  std::optional<LocalFrame> frame_;
};

}  // namespace gss::io
