#pragma once
/** @file rawlog_plugin.h
 *  MRPT-free entry points of libgss_obs.so for programs that load it at run time (dlopen) instead
 *  of linking it. Linking MRPT pulls ~170 shared libraries into the process: measured, `gssrtk
 *  --help` then takes 0.2 s and 66 MB instead of 0.02 s and 5 MB. So the CLI loads the plugin only
 *  for the commands that touch rawlogs. The same library is the rawlog-edit/RawLogViewer plugin. */
#include <memory>
#include <string>
#include <vector>

#include "gss/io/solution_writer.h"
#include "gss/obs/gnss_rawlog.h"

namespace gss::obs {

/** A GNSS rawlog as a stream of epochs (what `gssrtk solve --rawlog` reads). */
class GnssEpochSource {
 public:
  virtual ~GnssEpochSource() = default;
  virtual bool next(GnssRawlogEpoch& out) = 0;
  virtual const gss::gnss::RinexObsHeader* header(StationRole role) const = 0;
  virtual const gss::gnss::NavigationData& navigation() const = 0;
  virtual std::size_t epochsRead() const = 0;
};

/** Function table of the plugin. Errors are thrown as gss::gnss::InputError / std::runtime_error. */
struct RawlogPluginApi {
  static constexpr int kAbiVersion = 2;  ///< 2: openSolutionWriter
  int abiVersion = kAbiVersion;
  ConvertSummary (*rinexToRawlog)(const std::string& roverPath, const std::string& basePath,
                                  const std::vector<std::string>& navPaths, const std::string& outPath) = nullptr;
  std::vector<std::string> (*rawlogToRinex)(const std::string& rawlogPath, const std::string& outDir,
                                            ConvertSummary* summary) = nullptr;
  std::unique_ptr<GnssEpochSource> (*openRawlog)(const std::string& path) = nullptr;
  /** The MRPT solution outputs (gss/obs/solution_mrpt_writers.h): kind "rawlog" or "pose3d". */
  std::unique_ptr<gss::io::SolutionWriter> (*openSolutionWriter)(const std::string& kind,
                                                                 const std::string& path) = nullptr;
};

}  // namespace gss::obs

/** The symbol a loader looks up with dlsym. */
extern "C" const gss::obs::RawlogPluginApi* gss_obs_rawlog_plugin_api();
