#include "gss/obs/CObservationGnssRaw.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "archive_util.h"

namespace gss::obs {

IMPLEMENTS_SERIALIZABLE(CObservationGnssRaw, mrpt::obs::CObservation, gss::obs)

namespace {
constexpr int64_t kUnixMinusGpsEpoch_s = 315964800;          // 1980-01-06 - 1970-01-01
constexpr int64_t kFiletimeMinusUnixEpoch_s = 11644473600;   // 1970-01-01 - 1601-01-01 (MRPT ticks origin)
constexpr int64_t kTicksPerSecond = 10000000;                // TTimeStamp: 100 ns ticks
constexpr uint32_t kMaxSatellites = 1024, kMaxSignals = 65535;
}  // namespace

mrpt::system::TTimeStamp gpstToMrptTimestamp(const gss::gnss::GpsTime& t) {
  // UTC = GPST - (GPS-UTC); ticks = (UTC seconds since 1601) * 1e7, fraction rounded to 100 ns.
  const int64_t utcUnix_s = t.wholeSeconds() + kUnixMinusGpsEpoch_s - gss::gnss::gpsMinusUtc_s(t);
  const int64_t ticks = (utcUnix_s + kFiletimeMinusUnixEpoch_s) * kTicksPerSecond +
                        int64_t(std::llround(t.fraction() * double(kTicksPerSecond)));
  return mrpt::Clock::time_point(mrpt::Clock::duration(ticks));
}

void CObservationGnssRaw::setGpsTime(const gss::gnss::GpsTime& t) {
  epoch.time = t;
  timestamp = gpstToMrptTimestamp(t);
}

void CObservationGnssRaw::setAntennaDeltaHen(const Eigen::Vector3d& hen_m) {
  sensorPose = mrpt::poses::CPose3D(hen_m[1], hen_m[2], hen_m[0], 0, 0, 0);
}

Eigen::Vector3d CObservationGnssRaw::antennaDeltaHen() const {
  return {sensorPose.z(), sensorPose.x(), sensorPose.y()};
}

uint8_t CObservationGnssRaw::serializeGetVersion() const { return 0; }

void CObservationGnssRaw::serializeTo(mrpt::serialization::CArchive& out) const {
  using namespace detail;
  out << timestamp;
  writeString(out, sensorLabel);
  writeTime(out, epoch.time);
  out << uint8_t(epoch.flag) << epoch.receiverClockOffset_s;
  out << hasApproxPosition;
  writeVec3(out, approxPosition_m);
  out << sensorPose.x() << sensorPose.y() << sensorPose.z() << sensorPose.yaw() << sensorPose.pitch() << sensorPose.roll();
  if (epoch.satellites.size() > kMaxSatellites || epoch.signals.size() > kMaxSignals)
    throw std::runtime_error("CObservationGnssRaw: too many satellites or signals to store");
  out << uint32_t(epoch.satellites.size());
  for (const auto& s : epoch.satellites) {
    writeSat(out, s.sat);
    out << s.firstSignal << s.numSignals << s.glonassChannel << s.glonassChannelKnown;
  }
  out << uint32_t(epoch.signals.size());
  for (const auto& g : epoch.signals) {
    out << int8_t(g.code.band) << int8_t(g.code.attribute);
    out << g.pseudorange_m << g.carrierPhase_cyc << g.doppler_Hz << g.cn0_dBHz << g.lli << g.ssi;
  }
}

void CObservationGnssRaw::serializeFrom(mrpt::serialization::CArchive& in, uint8_t version) {
  using namespace detail;
  if (version != 0) MRPT_THROW_UNKNOWN_SERIALIZATION_VERSION(version);
  in >> timestamp;
  sensorLabel = readString(in);
  epoch.clear();
  epoch.time = readTime(in);
  const auto flag = in.ReadPOD<uint8_t>();
  if (flag > uint8_t(gss::gnss::EpochFlag::CycleSlipRecords))
    throw std::runtime_error("CObservationGnssRaw: invalid epoch flag " + std::to_string(flag));
  epoch.flag = gss::gnss::EpochFlag(flag);
  epoch.receiverClockOffset_s = in.ReadPOD<double>();
  hasApproxPosition = in.ReadPOD<bool>();
  approxPosition_m = readVec3(in);
  double p[6];
  for (double& v : p) v = in.ReadPOD<double>();
  sensorPose = mrpt::poses::CPose3D(p[0], p[1], p[2], p[3], p[4], p[5]);
  epoch.satellites.resize(readCount(in, kMaxSatellites, "satellite"));
  for (auto& s : epoch.satellites) {
    s.sat = readSat(in);
    s.firstSignal = in.ReadPOD<uint16_t>();
    s.numSignals = in.ReadPOD<uint16_t>();
    s.glonassChannel = in.ReadPOD<int8_t>();
    s.glonassChannelKnown = in.ReadPOD<bool>();
  }
  epoch.signals.resize(readCount(in, kMaxSignals, "signal"));
  for (auto& g : epoch.signals) {
    g.code.band = char(in.ReadPOD<int8_t>());
    g.code.attribute = char(in.ReadPOD<int8_t>());
    g.pseudorange_m = in.ReadPOD<double>();
    g.carrierPhase_cyc = in.ReadPOD<double>();
    g.doppler_Hz = in.ReadPOD<double>();
    g.cn0_dBHz = in.ReadPOD<double>();
    g.lli = in.ReadPOD<uint8_t>();
    g.ssi = in.ReadPOD<uint8_t>();
  }
  for (const auto& s : epoch.satellites)
    if (size_t(s.firstSignal) + s.numSignals > epoch.signals.size())
      throw std::runtime_error("CObservationGnssRaw: satellite " + s.sat.toString() + " refers to signals beyond the list");
}

namespace {
void printValue(std::ostream& o, const char* fmt, double v, int width) {
  char buf[32];
  if (gss::gnss::hasValue(v)) std::snprintf(buf, sizeof buf, fmt, v);
  else std::snprintf(buf, sizeof buf, "%*s", width, "-");
  o << buf;
}
}  // namespace

void CObservationGnssRaw::getDescriptionAsText(std::ostream& o) const {
  CObservation::getDescriptionAsText(o);
  char buf[256];
  int perSystem[gss::gnss::kNumSystems] = {};
  for (const auto& s : epoch.satellites) ++perSystem[int(s.sat.sys)];
  o << "GNSS raw observations (gss::obs::CObservationGnssRaw)\n";
  std::snprintf(buf, sizeof buf, "  GPST %s  week %d  tow %.7f s\n", epoch.time.toString(7).c_str(), epoch.time.week(),
                epoch.time.tow_s());
  o << buf << "  epoch flag " << int(epoch.flag) << ", receiver clock offset ";
  printValue(o, "%.12f s", epoch.receiverClockOffset_s, 1);
  o << "\n  " << epoch.satellites.size() << " satellites (";
  bool first = true;
  for (int i = 0; i < gss::gnss::kNumSystems; ++i) {
    if (!perSystem[i]) continue;
    o << (first ? "" : ", ") << gss::gnss::systemLetter(gss::gnss::GnssSystem(i)) << " " << perSystem[i];
    first = false;
  }
  o << "), " << epoch.signals.size() << " signals\n";
  if (hasApproxPosition) {
    std::snprintf(buf, sizeof buf, "  approx. position ECEF %.4f %.4f %.4f m\n", approxPosition_m.x(), approxPosition_m.y(),
                  approxPosition_m.z());
    o << buf;
  }
  const Eigen::Vector3d hen = antennaDeltaHen();
  std::snprintf(buf, sizeof buf, "  antenna delta H/E/N %.4f %.4f %.4f m\n\n", hen[0], hen[1], hen[2]);
  o << buf;
  o << " sat code  pseudorange_m    carrier_cyc    doppler_Hz  C/N0_dBHz LLI SSI  k\n";
  for (const auto& s : epoch.satellites) {
    for (auto* g = epoch.begin(s); g != epoch.end(s); ++g) {
      o << " " << s.sat.toString() << " " << g->code.toString() << " ";
      printValue(o, "%15.3f", g->pseudorange_m, 15);
      printValue(o, "%15.3f", g->carrierPhase_cyc, 15);
      printValue(o, "%14.3f", g->doppler_Hz, 14);
      printValue(o, "%11.2f", g->cn0_dBHz, 11);
      std::snprintf(buf, sizeof buf, " %3d %3d", int(g->lli), int(g->ssi));
      o << buf;
      if (s.glonassChannelKnown) {
        std::snprintf(buf, sizeof buf, " %2d", int(s.glonassChannel));
        o << buf;
      }
      o << "\n";
    }
  }
}

}  // namespace gss::obs
