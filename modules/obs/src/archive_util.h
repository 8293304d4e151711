#pragma once
// Little helpers shared by the serializers of the gss::obs classes. Every count read from a file
// is bounded before anything is allocated, so garbage input cannot ask for gigabytes.
#include <mrpt/serialization/CArchive.h>

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"

namespace gss::obs::detail {

using mrpt::serialization::CArchive;

inline void writeTime(CArchive& out, const gss::gnss::GpsTime& t) {
  out << int64_t(t.wholeSeconds()) << t.fraction();
}
inline gss::gnss::GpsTime readTime(CArchive& in) {
  const auto sec = in.ReadPOD<int64_t>();
  const auto frac = in.ReadPOD<double>();
  if (!(frac >= 0.0 && frac < 1.0)) throw std::runtime_error("invalid time fraction in stored object");
  return gss::gnss::GpsTime::fromSeconds(sec, frac);
}

inline void writeVec3(CArchive& out, const Eigen::Vector3d& v) { out << v.x() << v.y() << v.z(); }
inline Eigen::Vector3d readVec3(CArchive& in) {
  Eigen::Vector3d v;
  v.x() = in.ReadPOD<double>();
  v.y() = in.ReadPOD<double>();
  v.z() = in.ReadPOD<double>();
  return v;
}

inline void writeSat(CArchive& out, gss::gnss::SatId s) { out << uint8_t(s.sys) << uint8_t(s.prn); }
inline gss::gnss::SatId readSat(CArchive& in) {
  const auto sys = in.ReadPOD<uint8_t>();
  const auto prn = in.ReadPOD<uint8_t>();
  if (sys >= gss::gnss::kNumSystems) throw std::runtime_error("invalid satellite system " + std::to_string(sys) + " in stored object");
  return gss::gnss::SatId(gss::gnss::GnssSystem(sys), prn);
}

/** A uint32 count, checked against `maxCount` before the caller allocates. */
inline uint32_t readCount(CArchive& in, uint32_t maxCount, const char* what) {
  const auto n = in.ReadPOD<uint32_t>();
  if (n > maxCount)
    throw std::runtime_error(std::string("implausible ") + what + " count " + std::to_string(n) + " in stored object");
  return n;
}

/** Strings as uint16 length + bytes (bounded, unlike a 32-bit length read from garbage). */
inline void writeString(CArchive& out, const std::string& s) {
  if (s.size() > 65535) throw std::runtime_error("string too long to store (" + std::to_string(s.size()) + " bytes)");
  out << uint16_t(s.size());
  if (!s.empty()) out.WriteBuffer(s.data(), s.size());
}
inline std::string readString(CArchive& in) {
  const auto n = in.ReadPOD<uint16_t>();
  std::string s(n, '\0');
  if (n > 0 && in.ReadBuffer(s.data(), n) != n) throw std::runtime_error("truncated string in stored object");
  return s;
}

}  // namespace gss::obs::detail
