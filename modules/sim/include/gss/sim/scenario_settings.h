#pragma once
/** @file scenario_settings.h
 *  Reading the simulator's settings from a ScenarioConfig: one function per component, each key
 *  with its default (the defaults are the "open sky, geodetic receiver" case). */
#include <memory>
#include <optional>

#include "gss/gnss/time.h"
#include "gss/sim/receiver_simulator.h"
#include "gss/sim/scenario_config.h"
#include "gss/sim/trajectory.h"
#include "gss/sim/urban_canyon.h"

namespace gss::sim {

struct OutageSettings {
  double perHour = 0;   ///< rover outages (no observations at all) per hour
  double mean_s = 5;    ///< mean duration (exponential, at least 1 s)
};

/** [scenario] systems + [signals] gps/galileo/beidou/qzss/glonass. */
SignalSet signalSetFromConfig(const ScenarioConfig& cfg);
NoiseSettings noiseFromConfig(const ScenarioConfig& cfg);
CanyonSettings canyonFromConfig(const ScenarioConfig& cfg);
CanyonErrorSettings canyonErrorsFromConfig(const ScenarioConfig& cfg);
FaultSettings faultsFromConfig(const ScenarioConfig& cfg);
OutageSettings outagesFromConfig(const ScenarioConfig& cfg);
/** [<section>] offset_s, drift_sps, random_walk_sps, ms_jumps (section base_clock or rover_clock). */
ClockSettings clockFromConfig(const ScenarioConfig& cfg, const std::string& section, const ClockSettings& defaults);
AtmosphereSettings atmosphereFromConfig(const ScenarioConfig& cfg);
/** "YYYY-MM-DD hh:mm:ss[.s]" (GPST) of `key`, or nullopt when absent. */
std::optional<gnss::GpsTime> timeFromConfig(const ScenarioConfig& cfg, const std::string& key);
/** [base] ecef = x,y,z or llh = lat_deg,lon_deg,h_m; default Stuttgart (the Spirent base). */
Eigen::Vector3d basePositionFromConfig(const ScenarioConfig& cfg);
/** [rover] trajectory = static | straight | loop | city_grid | csv and its keys. */
std::unique_ptr<Trajectory> trajectoryFromConfig(const ScenarioConfig& cfg, const Eigen::Vector3d& base_m,
                                                 const gnss::GpsTime& start, double duration_s, uint64_t seed);

}  // namespace gss::sim
