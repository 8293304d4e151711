#pragma once
// Shared helpers of the sim unit tests: a nominal-constellation store and a scratch folder.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "gss/gnss/ephemeris_store.h"
#include "gss/sim/nominal_constellation.h"

namespace gss::sim::test {

inline gnss::GpsTime testStart() { return gnss::GpsTime::fromCalendar({2023, 1, 8, 10, 0, 0.0}); }

inline gnss::NavigationData nominalNav(double hours = 2) {
  NominalConstellationSettings s;
  s.reference = s.first = testStart();
  s.last = testStart() + hours * 3600.0;
  return makeNominalNavigation(s);
}

inline std::string scratchDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("gss_sim_ut_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace gss::sim::test
