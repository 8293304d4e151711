#pragma once
/** @file ephemeris_store.h
 *  Holds broadcast ephemerides of all systems and answers "where is satellite S, and what is its
 *  clock, at GPST t", choosing the ephemeris by validity interval and health. Also the signal
 *  geometry helpers: emission-time iteration and the Sagnac-corrected geometric range. */
#include <optional>
#include <string>
#include <vector>

#include "gss/gnss/ephemeris.h"

namespace gss::gnss {

class EphemerisStore {
 public:
  EphemerisStore() = default;
  explicit EphemerisStore(const NavigationData& nav) { add(nav); }
  /** Adds the records of another navigation file (duplicates are dropped). */
  void add(const NavigationData& nav);

  /** Satellite position/velocity (ECEF at t), clock bias (with relativistic term) and drift at GPST
   *  `t` (the signal's transmission time in GPST). False when no valid, healthy ephemeris covers t. */
  bool satelliteState(SatId sat, const GpsTime& t, SatelliteState& out) const;
  /** Broadcast group delay [s] to add to the clock for a single-frequency code on `band` (GPS TGD
   *  scaled by (f1/f)^2, Galileo BGD, BeiDou TGD1/TGD2); 0 when unknown. */
  double groupDelay_s(SatId sat, char band, const GpsTime& t) const;
  /** GLONASS FDMA channel from the navigation data, if known. */
  std::optional<int> glonassChannel(SatId sat) const;

  const IonoParameters& iono() const { return iono_; }
  std::size_t size() const;
  /** Satellites with at least one ephemeris. */
  std::vector<SatId> satellites() const;

 private:
  const KeplerEphemeris* selectKepler(SatId sat, const GpsTime& t) const;
  const GlonassEphemeris* selectGlonass(SatId sat, const GpsTime& t) const;
  std::vector<std::vector<KeplerEphemeris>> kepler_;     // by SatId::denseIndex, sorted by toe
  std::vector<std::vector<GlonassEphemeris>> glonass_;   // by SatId::denseIndex, sorted by toe
  IonoParameters iono_;
};

/** The satellite as seen by a receiver at reception time `rxTime` (GPST) with measured pseudorange:
 *  transmission time t_tx = rxTime - P/c - dt_sat(t_tx) (iterated), and the satellite state at
 *  t_tx in the ECEF frame of t_tx. The range to a receiver then comes from geometricRangeSagnac_m,
 *  which accounts for the Earth's rotation during the signal's travel. */
struct SignalGeometry {
  GpsTime txTime;
  SatelliteState sat;  ///< at txTime, ECEF frame of txTime
};
bool computeSignalGeometry(const EphemerisStore& store, SatId sat, const GpsTime& rxTime, double pseudorange_m,
                           SignalGeometry& out);

/** Geometric range [m] from receiver to satellite with the Earth-rotation (Sagnac) correction,
 *  given the satellite position at transmission expressed in the ECEF frame of transmission. */
double geometricRangeSagnac_m(const Eigen::Vector3d& satAtTx_m, const Eigen::Vector3d& rx_m);

/** Earth rotation rate [rad/s] of a system's reference frame. */
double earthRotationRate_radps(GnssSystem sys);

}  // namespace gss::gnss
