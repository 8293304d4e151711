#pragma once
/** @file solution_record.h
 *  The one solution record every output writer takes (PosRecord), the run description its header
 *  shows (PosHeader, alias SolutionMeta) and the RTKLIB quality flag. Positions and covariances are
 *  ECEF; writers convert to geodetic / ENU themselves (gss/io/local_frame.h). */
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/time.h"

namespace gss::io {

/** Solution quality flag as RTKLIB's Q column. */
enum class SolutionQuality : int { None = 0, Fix = 1, Float = 2, Sbas = 3, Dgps = 4, Single = 5, Ppp = 6 };

/** "fix", "float", "sbas", "dgps", "single", "ppp" ("none" for None or an unknown value). */
const char* toString(SolutionQuality q);

struct PosHeader {
  std::string program;                  ///< e.g. "gssrtk 0.1.0"
  std::vector<std::string> inputFiles;
  std::string mode;                     ///< e.g. "single"
  std::vector<std::string> options;     ///< "key = value" lines
  /** Origin of the local east/north/up frame of the CSV, TUM and CPose3DInterpolator outputs (ECEF).
   *  Writers that need it throw std::invalid_argument from writeHeader() without it;
   *  SolutionOutputSet fills it (by default with the first solution) before any header is written. */
  std::optional<Eigen::Vector3d> origin_ecef_m;
  std::string originSource;             ///< how the origin was chosen, e.g. "base position", "--origin"
};
/** What a writer's header shows: the same for every output of one run. */
using SolutionMeta = PosHeader;

struct PosRecord {
  gnss::GpsTime time;                                       ///< GPST
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();     ///< ECEF
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  ///< ECEF
  SolutionQuality quality = SolutionQuality::Single;
  int numSatellites = 0;
  double age_s = 0.0;
  double ratio = 0.0;
};

/** True when every number of the record is finite and the position is not the Earth's centre:
 *  writers never write any other record (no NaN in an output). */
bool isWritableRecord(const PosRecord& r);

}  // namespace gss::io
