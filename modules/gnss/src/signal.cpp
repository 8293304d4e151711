#include "gss/gnss/signal.h"

#include "gss/gnss/constants.h"

namespace gss::gnss {

ObsKind obsKindFromLetter(char c) {
  switch (c) {
    case 'C': case 'P': return ObsKind::Code;  // 'P' only in RINEX 2 types
    case 'L': return ObsKind::Phase;
    case 'D': return ObsKind::Doppler;
    case 'S': return ObsKind::Strength;
    case 'X': return ObsKind::Channel;
    default: return ObsKind::Unknown;
  }
}

bool isGlonassFdmaBand(GnssSystem sys, char band) { return sys == GnssSystem::GLONASS && (band == '1' || band == '2'); }

double carrierFrequency_Hz(GnssSystem sys, char band, int k) {
  switch (sys) {
    case GnssSystem::GPS:
    case GnssSystem::QZSS:
      switch (band) {
        case '1': return kFreqL1_Hz;
        case '2': return kFreqL2_Hz;
        case '5': return kFreqL5_Hz;
        case '6': return sys == GnssSystem::QZSS ? kFreqE6_Hz : 0.0;  // QZSS L6 (LEX)
        default: return 0.0;
      }
    case GnssSystem::Galileo:
      switch (band) {
        case '1': return kFreqL1_Hz;
        case '5': return kFreqL5_Hz;
        case '7': return kFreqE5b_Hz;
        case '8': return kFreqE5_Hz;
        case '6': return kFreqE6_Hz;
        default: return 0.0;
      }
    case GnssSystem::BeiDou:
      switch (band) {
        case '2': return kFreqB1I_Hz;
        case '1': return kFreqL1_Hz;  // B1C
        case '5': return kFreqL5_Hz;  // B2a
        case '7': return kFreqE5b_Hz; // B2I / B2b
        case '8': return kFreqE5_Hz;  // B2a+b
        case '6': return kFreqB3_Hz;
        default: return 0.0;
      }
    case GnssSystem::GLONASS:
      if (k < -7 || k > 13) return 0.0;
      switch (band) {
        case '1': return kFreqGloG1_Hz + k * kFreqGloG1Step_Hz;
        case '2': return kFreqGloG2_Hz + k * kFreqGloG2Step_Hz;
        case '3': return kFreqGloG3_Hz;
        case '4': return kFreqGloG1a_Hz;
        case '6': return kFreqGloG2a_Hz;
        default: return 0.0;
      }
    case GnssSystem::SBAS:
      return band == '1' ? kFreqL1_Hz : band == '5' ? kFreqL5_Hz : 0.0;
    case GnssSystem::IRNSS:
      return band == '5' ? kFreqL5_Hz : band == '9' ? 2492.028e6 : 0.0;
  }
  return 0.0;
}

double carrierWavelength_m(GnssSystem sys, char band, int k) {
  const double f = carrierFrequency_Hz(sys, band, k);
  return f > 0.0 ? kSpeedOfLight_mps / f : 0.0;
}

const char* bandName(GnssSystem sys, char band) {
  switch (sys) {
    case GnssSystem::GPS:
    case GnssSystem::QZSS:
    case GnssSystem::SBAS:
      return band == '1' ? "L1" : band == '2' ? "L2" : band == '5' ? "L5" : band == '6' ? "L6" : "?";
    case GnssSystem::Galileo:
      return band == '1' ? "E1" : band == '5' ? "E5a" : band == '7' ? "E5b" : band == '8' ? "E5" : band == '6' ? "E6" : "?";
    case GnssSystem::BeiDou:
      return band == '2' ? "B1I" : band == '1' ? "B1C" : band == '5' ? "B2a" : band == '7' ? "B2b" : band == '8' ? "B2" : band == '6' ? "B3" : "?";
    case GnssSystem::GLONASS:
      return band == '1' ? "G1" : band == '2' ? "G2" : band == '3' ? "G3" : band == '4' ? "G1a" : band == '6' ? "G2a" : "?";
    case GnssSystem::IRNSS:
      return band == '5' ? "L5" : band == '9' ? "S" : "?";
  }
  return "?";
}

std::string rinex2ToRinex3Type(const std::string& t, GnssSystem sys) {
  if (t.size() != 2) return {};
  const char kind = t[0], band = t[1];
  char kind3 = kind == 'P' ? 'C' : kind;
  if (obsKindFromLetter(kind3) == ObsKind::Unknown || obsKindFromLetter(kind3) == ObsKind::Channel) return {};
  char attr = 'C';
  switch (sys) {
    case GnssSystem::GPS:
      // RINEX 2: C1 = C/A, P1/P2 = P(Y) (semi-codeless W in modern receivers), L1/L2 tracked on the
      // P(Y) code for L2 (W). C2 is L2C (RINEX 2.12 tables: X). 5 = L5 (X).
      if (band == '1') attr = kind == 'P' ? 'W' : 'C';
      else if (band == '2') attr = (kind == 'C') ? 'X' : 'W';
      else if (band == '5') attr = 'X';
      else return {};
      break;
    case GnssSystem::GLONASS:
      if (band == '1' || band == '2') attr = kind == 'P' ? 'P' : 'C';
      else return {};
      break;
    case GnssSystem::Galileo:
      if (band == '1' || band == '5' || band == '7' || band == '8' || band == '6') attr = 'X';
      else return {};
      break;
    case GnssSystem::BeiDou:
      if (band == '2' || band == '7' || band == '6') attr = 'I';
      else if (band == '1') return std::string{kind3, '2', 'I'};  // RINEX 2.12 "C1" for BDS is B1I
      else return {};
      break;
    case GnssSystem::QZSS:
      if (band == '1') attr = 'C';
      else if (band == '2' || band == '5') attr = 'X';
      else return {};
      break;
    case GnssSystem::SBAS:
      if (band == '1') attr = 'C';
      else if (band == '5') attr = 'X';
      else return {};
      break;
    case GnssSystem::IRNSS:
      if (band == '5' || band == '9') attr = 'A';
      else return {};
      break;
  }
  return std::string{kind3, band, attr};
}

char normaliseBeidouBand(char band, double rinexVersion) {
  if (rinexVersion < 3.015 && rinexVersion >= 3.0 && band == '1') return '2';
  return band;
}

}  // namespace gss::gnss
