#include "solve_inputs.h"

#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "rawlog_source.h"

namespace gss::app {

SolveInputs openSolveInputs(const SolveArgs& a, bool useBase) {
  SolveInputs in;
  if (!a.rawlog.empty()) {
    auto rover = std::make_unique<RawlogStationSource>(a.rawlog, obs::StationRole::Rover);
    in.nav = rover->navigation();
    in.rover = std::move(rover);
    if (useBase) in.base = std::make_unique<RawlogStationSource>(a.rawlog, obs::StationRole::Base);
    in.inputFiles.push_back(a.rawlog);
    in.navigationName = a.rawlog;
  }
  for (const std::string& path : a.nav) gnss::readRinexNav(path, in.nav);
  if (a.rawlog.empty()) {
    in.rover = std::make_unique<gnss::RinexObsReader>(a.rover);
    in.inputFiles.push_back(a.rover);
    if (useBase) {
      in.base = std::make_unique<gnss::RinexObsReader>(a.base);
      in.inputFiles.push_back(a.base);
    } else if (!a.base.empty()) {
      gnss::RinexObsReader checkBase(a.base);  // validated, not used
    }
    in.navigationName = a.nav.front();  // --nav is required without --rawlog
  }
  in.inputFiles.insert(in.inputFiles.end(), a.nav.begin(), a.nav.end());
  return in;
}

}  // namespace gss::app
