#pragma once
/** @file solution_format.h
 *  The output formats of `gssrtk solve --out`, their names (for --format) and the file name
 *  rules that choose one when --format is not given (longest matching suffix, case-insensitive):
 *    .llh.pos, .llh -> llh (RTKLIB .pos, lat/lon/height)   .pos -> pos (RTKLIB .pos, ECEF x/y/z)
 *    .csv -> csv   .tum -> tum   .kml -> kml   .geojson -> geojson   .nmea, .nma -> nmea
 *    .rawlog -> rawlog (MRPT, CObservationGPS)   .pose3d, .pose3d.txt -> pose3d (CPose3DInterpolator text)
 *  Anything else (.txt, .json, no extension) needs --format. */
#include <memory>
#include <optional>
#include <string>

#include "gss/io/solution_writer.h"

namespace gss::io {

enum class SolutionFormat { PosXyz, PosLlh, Csv, Tum, Kml, GeoJson, Nmea, Rawlog, Pose3d };

/** The --format name: "pos", "llh", "csv", "tum", "kml", "geojson", "nmea", "rawlog", "pose3d". */
const char* toString(SolutionFormat f);
/** From a --format name ("xyz" is accepted for "pos"); nullopt when unknown. */
std::optional<SolutionFormat> solutionFormatFromName(const std::string& name);
/** From the file name's suffix, as in the table above; nullopt when none matches. */
std::optional<SolutionFormat> solutionFormatFromPath(const std::string& path);
/** "pos, llh, csv, ..." for messages. */
std::string solutionFormatNames();
/** Rawlog and pose3d are written by the MRPT plugin (libgss_obs.so), not by this library. */
bool needsMrpt(SolutionFormat f);
/** A writer of the formats this library writes (every one but needsMrpt()); throws
 *  gnss::InputError when the file cannot be created, std::invalid_argument for an MRPT format. */
std::unique_ptr<SolutionWriter> makeSolutionWriter(SolutionFormat f, const std::string& path);

}  // namespace gss::io
