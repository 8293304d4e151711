#pragma once
/** @file signal.h
 *  RINEX 3 observation codes and carrier frequencies. A RINEX 3 observation type "L2W" is an
 *  observation kind ('C' code, 'L' phase, 'D' Doppler, 'S' signal strength), a band digit ('2')
 *  and a tracking attribute ('W'). */
#include <cstdint>
#include <string>

#include "gss/gnss/satellite.h"

namespace gss::gnss {

/** Band digit and tracking attribute of a signal, e.g. {'1','C'} for GPS L1 C/A. */
struct SignalCode {
  char band = '1';       ///< RINEX band digit '1'..'9'
  char attribute = 'C';  ///< RINEX attribute letter (C, P, W, L, Q, I, X, ...)

  std::string toString() const { return std::string{band, attribute}; }
  friend bool operator==(SignalCode a, SignalCode b) { return a.band == b.band && a.attribute == b.attribute; }
  friend bool operator!=(SignalCode a, SignalCode b) { return !(a == b); }
  friend bool operator<(SignalCode a, SignalCode b) { return a.band < b.band || (a.band == b.band && a.attribute < b.attribute); }
};

/** Observation kind letter of a RINEX observation type. */
enum class ObsKind : uint8_t { Code, Phase, Doppler, Strength, Channel, Unknown };
ObsKind obsKindFromLetter(char c);

/** Carrier frequency [Hz] of a band for a system; GLONASS FDMA bands 1 and 2 need the channel
 *  number k in [-7, 6]. Returns 0 for a band the system does not have. */
double carrierFrequency_Hz(GnssSystem sys, char band, int glonassChannel = 0);
/** Wavelength [m] = c / f; 0 where the frequency is unknown. */
double carrierWavelength_m(GnssSystem sys, char band, int glonassChannel = 0);
/** True for GLONASS FDMA bands (1 and 2), whose frequency depends on the channel. */
bool isGlonassFdmaBand(GnssSystem sys, char band);
/** Human name of a band: "L1", "L2", "L5", "E1", "E5a", "E5b", "E5", "E6", "B1I", "B1C", "B2a",
 *  "B2b", "B3", "G1", "G2", "G3", ...; "?" if unknown. */
const char* bandName(GnssSystem sys, char band);

/** RINEX 2 observation type ("C1", "P2", "L1", "D2", "S5", "C7", ...) mapped to the RINEX 3 type for
 *  a system, following the RINEX 3 conversion conventions (P -> W for GPS L1/L2, C1 -> 1C). Returns
 *  an empty string for a type that has no RINEX 3 equivalent. */
std::string rinex2ToRinex3Type(const std::string& rinex2Type, GnssSystem sys);

/** RINEX 3.01 named BeiDou B1I band '1'; 3.02+ name it '2'. Maps the band of a BeiDou type read
 *  from a file of `version` to today's convention. */
char normaliseBeidouBand(char band, double rinexVersion);

}  // namespace gss::gnss
