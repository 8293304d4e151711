#pragma once
/** @file rtklib_conf.h
 *  Reads an RTKLIB processing options file (`rnx2rtkp -k FILE`, rtkpost's "Save": lines
 *  `key =value  # comment`) and translates the keys that have a gssrtk counterpart into settings
 *  of an IniConfig (remembering the .conf file and line, so a bad value is reported there) and
 *  into solve arguments (mode, base position, solution format). Keys without a counterpart are
 *  listed, never silently dropped, so an RTKLIB user sees what did not carry over. Enumerations
 *  are accepted by name ("kinematic") or by RTKLIB's index ("2"). */
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ini_config.h"

namespace gss::app {

struct RtklibConfImport {
  std::optional<std::string> mode;                ///< spp, forward, backward or fbkf (pos1-posmode, pos1-soltype)
  std::optional<Eigen::Vector3d> basePosition_m;  ///< ECEF, from ant2-postype llh/xyz and ant2-pos1..3
  std::optional<std::string> solutionFormat;      ///< out-solformat: xyz, llh, enu or nmea
  std::vector<std::string> ignored;               ///< "key=value (line N): why" of keys not carried over
};

/** True for a file named *.conf (RTKLIB's convention; our own settings files are *.ini). */
bool isRtklibConfName(const std::string& path);

/** Reads `path` and adds its translated settings to `cfg` (rtk.* keys, or spp.* for posmode single).
 *  Throws gnss::InputError (file, line, problem) on an unreadable file, a malformed line or a value
 *  of a translated key that RTKLIB itself would reject or that gssrtk cannot honour. */
RtklibConfImport importRtklibConf(const std::string& path, IniConfig& cfg);

}  // namespace gss::app
