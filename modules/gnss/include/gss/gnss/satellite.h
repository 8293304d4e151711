#pragma once
/** @file satellite.h
 *  Satellite systems and satellite identifiers ("G05", "R12", "E30", "C19", "J02"). */
#include <cstdint>
#include <bitset>
#include <functional>
#include <string>

namespace gss::gnss {

enum class GnssSystem : uint8_t { GPS = 0, GLONASS, Galileo, BeiDou, QZSS, SBAS, IRNSS };
constexpr int kNumSystems = 7;

/** RINEX system letter: G R E C J S I. */
char systemLetter(GnssSystem sys);
/** From a RINEX letter (' ' reads as GPS, as RINEX 2 allows); false for an unknown letter. */
bool systemFromLetter(char c, GnssSystem& out);
const char* systemName(GnssSystem sys);  ///< "GPS", "GLONASS", ...
/** True for the systems this project positions with (GPS, GLONASS, Galileo, BeiDou, QZSS);
 *  SBAS and IRNSS are parsed and skipped. */
bool isPositioningSystem(GnssSystem sys);

/** Largest PRN number (RINEX numbering: QZSS J01.., SBAS S20..S58 as PRN-100) per system. */
int maxPrn(GnssSystem sys);

/** One satellite: system plus RINEX PRN number (1-based). */
struct SatId {
  GnssSystem sys = GnssSystem::GPS;
  uint8_t prn = 0;

  constexpr SatId() = default;
  constexpr SatId(GnssSystem s, int p) : sys(s), prn(uint8_t(p)) {}
  bool valid() const { return prn >= 1 && prn <= maxPrn(sys); }
  /** "G05". */
  std::string toString() const;
  /** Parses a 3-character field "G05", "G 5" or " 5" (RINEX 2 GPS); false if malformed or out of range. */
  static bool parse(const char* s3, SatId& out);
  /** Dense index in [0, kMaxSatIndex) for lookup tables (not for filter states). */
  int denseIndex() const;
  static SatId fromDenseIndex(int index);

  friend bool operator==(SatId a, SatId b) { return a.sys == b.sys && a.prn == b.prn; }
  friend bool operator!=(SatId a, SatId b) { return !(a == b); }
  friend bool operator<(SatId a, SatId b) { return a.sys < b.sys || (a.sys == b.sys && a.prn < b.prn); }
};

constexpr int kMaxSatIndex = 40 + 32 + 40 + 64 + 10 + 39 + 14;

/** Bit mask of systems: bit i set = GnssSystem(i) enabled. */
using SystemMask = uint8_t;
constexpr SystemMask systemBit(GnssSystem s) { return SystemMask(1u << uint8_t(s)); }
/** Parses "G,R,E,C,J" or "GREC" into a mask; false on an unknown letter. */
bool parseSystemMask(const std::string& text, SystemMask& out);
std::string systemMaskToString(SystemMask mask);

/** A set of satellites (e.g. excluded ones), one bit per SatId::denseIndex. */
class SatelliteSet {
 public:
  void insert(SatId s) { bits_.set(std::size_t(s.denseIndex())); }
  bool contains(SatId s) const { return s.valid() && bits_.test(std::size_t(s.denseIndex())); }
  bool empty() const { return bits_.none(); }
  std::size_t size() const { return bits_.count(); }
  /** Parses a list of satellite ids separated by blanks or commas ("G01 R05,E11"); false and the
   *  offending token in `bad` if one is malformed. Ids are 3 characters (RINEX 3 style). */
  bool parse(const std::string& text, std::string* bad = nullptr);
  /** "G01,R05" in denseIndex order ("" when empty). */
  std::string toString() const;

 private:
  std::bitset<kMaxSatIndex> bits_;
};

}  // namespace gss::gnss

template <>
struct std::hash<gss::gnss::SatId> {
  std::size_t operator()(gss::gnss::SatId s) const noexcept { return std::size_t(s.denseIndex()); }
};
