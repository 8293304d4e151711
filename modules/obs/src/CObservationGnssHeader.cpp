#include "gss/obs/CObservationGnssHeader.h"

#include <cstdio>
#include <ostream>

#include "archive_util.h"

namespace gss::obs {

IMPLEMENTS_SERIALIZABLE(CObservationGnssHeader, mrpt::obs::CObservation, gss::obs)

namespace {
using namespace detail;
constexpr uint32_t kMaxListSize = 100000;

void writeStrings(CArchive& out, const std::vector<std::string>& v) {
  out << uint32_t(v.size());
  for (const auto& s : v) writeString(out, s);
}
std::vector<std::string> readStrings(CArchive& in, const char* what) {
  std::vector<std::string> v(readCount(in, kMaxListSize, what));
  for (auto& s : v) s = readString(in);
  return v;
}
// The string fields in their serialization order (one list for writing and reading).
template <class H>
auto stringFields(H& h) {
  return std::array{&h.programName, &h.runBy, &h.date, &h.markerName, &h.markerNumber, &h.markerType, &h.observer,
                    &h.agency, &h.receiverNumber, &h.receiverType, &h.receiverVersion, &h.antennaNumber, &h.antennaType,
                    &h.signalStrengthUnit};
}
}  // namespace

void CObservationGnssHeader::getSensorPose(mrpt::poses::CPose3D& out) const {
  const auto& d = header.antennaDeltaHen_m;
  out = mrpt::poses::CPose3D(d[1], d[2], d[0], 0, 0, 0);
}

void CObservationGnssHeader::setSensorPose(const mrpt::poses::CPose3D& p) {
  header.antennaDeltaHen_m = Eigen::Vector3d(p.z(), p.x(), p.y());
}

uint8_t CObservationGnssHeader::serializeGetVersion() const { return 0; }

void CObservationGnssHeader::serializeTo(mrpt::serialization::CArchive& out) const {
  const auto& h = header;
  out << timestamp;
  writeString(out, sensorLabel);
  out << h.version << int8_t(h.satelliteSystem);
  for (const std::string* s : stringFields(h)) writeString(out, *s);
  out << h.hasApproxPosition;
  writeVec3(out, h.approxPosition_m);
  writeVec3(out, h.antennaDeltaHen_m);
  for (const auto& types : h.obsTypes) writeStrings(out, types);
  writeStrings(out, h.rinex2ObsTypes);
  out << uint32_t(h.glonassChannels.size());
  for (const auto& [sat, k] : h.glonassChannels) {
    writeSat(out, sat);
    out << int32_t(k);
  }
  out << uint32_t(h.phaseShifts.size());
  for (const auto& ps : h.phaseShifts) {
    out << uint8_t(ps.sys);
    writeString(out, ps.obsType);
    out << ps.shift_cyc << uint32_t(ps.sats.size());
    for (auto sat : ps.sats) writeSat(out, sat);
  }
  out << h.interval_s << h.hasTimeOfFirstObs;
  const auto& c = h.timeOfFirstObs;
  out << int32_t(c.year) << int32_t(c.month) << int32_t(c.day) << int32_t(c.hour) << int32_t(c.minute) << c.second;
  out << uint8_t(h.timeSystem) << int32_t(h.leapSeconds);
  writeStrings(out, h.comments);
}

void CObservationGnssHeader::serializeFrom(mrpt::serialization::CArchive& in, uint8_t version) {
  if (version != 0) MRPT_THROW_UNKNOWN_SERIALIZATION_VERSION(version);
  auto& h = header;
  h = gss::gnss::RinexObsHeader();
  in >> timestamp;
  sensorLabel = readString(in);
  h.version = in.ReadPOD<double>();
  h.satelliteSystem = char(in.ReadPOD<int8_t>());
  for (std::string* s : stringFields(h)) *s = readString(in);
  h.hasApproxPosition = in.ReadPOD<bool>();
  h.approxPosition_m = readVec3(in);
  h.antennaDeltaHen_m = readVec3(in);
  for (auto& types : h.obsTypes) types = readStrings(in, "observation type");
  h.rinex2ObsTypes = readStrings(in, "RINEX 2 observation type");
  const uint32_t nChannels = readCount(in, kMaxListSize, "GLONASS slot");
  for (uint32_t i = 0; i < nChannels; ++i) {
    const auto sat = readSat(in);
    h.glonassChannels[sat] = in.ReadPOD<int32_t>();
  }
  h.phaseShifts.resize(readCount(in, kMaxListSize, "phase shift"));
  for (auto& ps : h.phaseShifts) {
    const auto sys = in.ReadPOD<uint8_t>();
    if (sys >= gss::gnss::kNumSystems) throw std::runtime_error("invalid system in stored phase shift");
    ps.sys = gss::gnss::GnssSystem(sys);
    ps.obsType = readString(in);
    ps.shift_cyc = in.ReadPOD<double>();
    ps.sats.resize(readCount(in, kMaxListSize, "phase-shift satellite"));
    for (auto& sat : ps.sats) sat = readSat(in);
  }
  h.interval_s = in.ReadPOD<double>();
  h.hasTimeOfFirstObs = in.ReadPOD<bool>();
  auto& c = h.timeOfFirstObs;
  for (int* v : {&c.year, &c.month, &c.day, &c.hour, &c.minute}) *v = in.ReadPOD<int32_t>();
  c.second = in.ReadPOD<double>();
  const auto ts = in.ReadPOD<uint8_t>();
  if (ts > uint8_t(gss::gnss::TimeSystem::UTC)) throw std::runtime_error("invalid time system in stored header");
  h.timeSystem = gss::gnss::TimeSystem(ts);
  h.leapSeconds = in.ReadPOD<int32_t>();
  h.comments = readStrings(in, "comment");
}

void CObservationGnssHeader::getDescriptionAsText(std::ostream& o) const {
  CObservation::getDescriptionAsText(o);
  const auto& h = header;
  char buf[256];
  o << "GNSS receiver header (gss::obs::CObservationGnssHeader)\n";
  std::snprintf(buf, sizeof buf, "  RINEX %.2f system %c, time system %s, interval %.3f s\n", h.version, h.satelliteSystem,
                gss::gnss::toString(h.timeSystem), h.interval_s);
  o << buf;
  o << "  marker '" << h.markerName << "' (" << h.markerNumber << ")  receiver '" << h.receiverType << "' "
    << h.receiverVersion << "  antenna '" << h.antennaType << "'\n";
  if (h.hasApproxPosition) {
    std::snprintf(buf, sizeof buf, "  approx. position ECEF %.4f %.4f %.4f m\n", h.approxPosition_m.x(), h.approxPosition_m.y(),
                  h.approxPosition_m.z());
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "  antenna delta H/E/N %.4f %.4f %.4f m\n", h.antennaDeltaHen_m[0], h.antennaDeltaHen_m[1],
                h.antennaDeltaHen_m[2]);
  o << buf;
  for (int i = 0; i < gss::gnss::kNumSystems; ++i) {
    if (h.obsTypes[i].empty()) continue;
    o << "  " << gss::gnss::systemLetter(gss::gnss::GnssSystem(i)) << " " << h.obsTypes[i].size() << " types:";
    for (const auto& t : h.obsTypes[i]) o << " " << t;
    o << "\n";
  }
  if (!h.glonassChannels.empty()) {
    o << "  GLONASS slots:";
    for (const auto& [sat, k] : h.glonassChannels) o << " " << sat.toString() << ":" << k;
    o << "\n";
  }
  for (const auto& ps : h.phaseShifts) o << "  phase shift " << ps.obsType << " " << ps.shift_cyc << " cyc\n";
}

}  // namespace gss::obs
