#include "gss/obs/CObservationGnssNav.h"

#include <cstdio>
#include <ostream>

#include "archive_util.h"

namespace gss::obs {

IMPLEMENTS_SERIALIZABLE(CObservationGnssNav, mrpt::obs::CObservation, gss::obs)

namespace {
using namespace detail;
using gss::gnss::GlonassEphemeris;
using gss::gnss::KeplerEphemeris;
constexpr uint32_t kMaxRecords = 2000000, kMaxCorrections = 1000;

void writeKepler(CArchive& out, const KeplerEphemeris& e) {
  writeSat(out, e.sat);
  out << uint8_t(e.message);
  writeTime(out, e.toc);
  writeTime(out, e.toe);
  writeTime(out, e.transmissionTime);
  out << e.toeSow_s << e.af0_s << e.af1_sps << e.af2_sps2 << e.iode << e.iodc;
  out << e.crs_m << e.crc_m << e.cus_rad << e.cuc_rad << e.cis_rad << e.cic_rad;
  out << e.deltaN_radps << e.m0_rad << e.e << e.sqrtA_sqrtm;
  out << e.omega0_rad << e.i0_rad << e.omega_rad << e.omegaDot_radps << e.iDot_radps;
  out << e.tgd_s[0] << e.tgd_s[1] << e.accuracy_m << int32_t(e.health) << int32_t(e.dataSources) << e.fitInterval_h;
}

void readKepler(CArchive& in, KeplerEphemeris& e) {
  e.sat = readSat(in);
  const auto msg = in.ReadPOD<uint8_t>();
  if (msg > uint8_t(gss::gnss::NavMessage::Unknown)) throw std::runtime_error("invalid navigation message kind in stored object");
  e.message = gss::gnss::NavMessage(msg);
  e.toc = readTime(in);
  e.toe = readTime(in);
  e.transmissionTime = readTime(in);
  for (double* v : {&e.toeSow_s, &e.af0_s, &e.af1_sps, &e.af2_sps2, &e.iode, &e.iodc, &e.crs_m, &e.crc_m, &e.cus_rad,
                    &e.cuc_rad, &e.cis_rad, &e.cic_rad, &e.deltaN_radps, &e.m0_rad, &e.e, &e.sqrtA_sqrtm, &e.omega0_rad,
                    &e.i0_rad, &e.omega_rad, &e.omegaDot_radps, &e.iDot_radps, &e.tgd_s[0], &e.tgd_s[1], &e.accuracy_m})
    *v = in.ReadPOD<double>();
  e.health = in.ReadPOD<int32_t>();
  e.dataSources = in.ReadPOD<int32_t>();
  e.fitInterval_h = in.ReadPOD<double>();
}

void writeGlonass(CArchive& out, const GlonassEphemeris& e) {
  writeSat(out, e.sat);
  writeTime(out, e.toe);
  writeTime(out, e.frameTime);
  out << e.tauN_s << e.gammaN;
  writeVec3(out, e.pos_m);
  writeVec3(out, e.vel_mps);
  writeVec3(out, e.acc_mps2);
  out << int32_t(e.health) << int32_t(e.frequencyChannel) << int32_t(e.ageOfOperation_days);
}

void readGlonass(CArchive& in, GlonassEphemeris& e) {
  e.sat = readSat(in);
  e.toe = readTime(in);
  e.frameTime = readTime(in);
  e.tauN_s = in.ReadPOD<double>();
  e.gammaN = in.ReadPOD<double>();
  e.pos_m = readVec3(in);
  e.vel_mps = readVec3(in);
  e.acc_mps2 = readVec3(in);
  e.health = in.ReadPOD<int32_t>();
  e.frequencyChannel = in.ReadPOD<int32_t>();
  e.ageOfOperation_days = in.ReadPOD<int32_t>();
}

template <std::size_t N>
void writeArray(CArchive& out, const std::array<double, N>& a) {
  for (double v : a) out << v;
}
template <std::size_t N>
void readArray(CArchive& in, std::array<double, N>& a) {
  for (double& v : a) v = in.ReadPOD<double>();
}
}  // namespace

uint8_t CObservationGnssNav::serializeGetVersion() const { return 0; }

void CObservationGnssNav::serializeTo(mrpt::serialization::CArchive& out) const {
  out << timestamp;
  writeString(out, sensorLabel);
  out << uint32_t(nav.kepler.size());
  for (const auto& e : nav.kepler) writeKepler(out, e);
  out << uint32_t(nav.glonass.size());
  for (const auto& e : nav.glonass) writeGlonass(out, e);
  const auto& io = nav.iono;
  out << io.hasGpsKlobuchar;
  writeArray(out, io.gpsAlpha);
  writeArray(out, io.gpsBeta);
  out << io.hasBeidouKlobuchar;
  writeArray(out, io.bdsAlpha);
  writeArray(out, io.bdsBeta);
  out << io.hasQzssKlobuchar;
  writeArray(out, io.qzsAlpha);
  writeArray(out, io.qzsBeta);
  out << io.hasGalileoNequick;
  writeArray(out, io.galileoAi);
  out << uint32_t(nav.timeCorrections.size());
  for (const auto& c : nav.timeCorrections) {
    writeString(out, c.type);
    out << c.a0_s << c.a1_sps << int32_t(c.refWeek) << c.refTow_s;
  }
  out << int32_t(nav.leapSeconds);
}

void CObservationGnssNav::serializeFrom(mrpt::serialization::CArchive& in, uint8_t version) {
  if (version != 0) MRPT_THROW_UNKNOWN_SERIALIZATION_VERSION(version);
  in >> timestamp;
  sensorLabel = readString(in);
  nav = gss::gnss::NavigationData();
  nav.kepler.resize(readCount(in, kMaxRecords, "Kepler ephemeris"));
  for (auto& e : nav.kepler) readKepler(in, e);
  nav.glonass.resize(readCount(in, kMaxRecords, "GLONASS ephemeris"));
  for (auto& e : nav.glonass) readGlonass(in, e);
  auto& io = nav.iono;
  io.hasGpsKlobuchar = in.ReadPOD<bool>();
  readArray(in, io.gpsAlpha);
  readArray(in, io.gpsBeta);
  io.hasBeidouKlobuchar = in.ReadPOD<bool>();
  readArray(in, io.bdsAlpha);
  readArray(in, io.bdsBeta);
  io.hasQzssKlobuchar = in.ReadPOD<bool>();
  readArray(in, io.qzsAlpha);
  readArray(in, io.qzsBeta);
  io.hasGalileoNequick = in.ReadPOD<bool>();
  readArray(in, io.galileoAi);
  nav.timeCorrections.resize(readCount(in, kMaxCorrections, "time correction"));
  for (auto& c : nav.timeCorrections) {
    c.type = readString(in);
    c.a0_s = in.ReadPOD<double>();
    c.a1_sps = in.ReadPOD<double>();
    c.refWeek = in.ReadPOD<int32_t>();
    c.refTow_s = in.ReadPOD<double>();
  }
  nav.leapSeconds = in.ReadPOD<int32_t>();
}

void CObservationGnssNav::getDescriptionAsText(std::ostream& o) const {
  CObservation::getDescriptionAsText(o);
  int kepler[gss::gnss::kNumSystems] = {};
  for (const auto& e : nav.kepler) ++kepler[int(e.sat.sys)];
  o << "GNSS navigation data (gss::obs::CObservationGnssNav)\n  " << nav.kepler.size() << " Kepler ephemerides (";
  bool first = true;
  for (int i = 0; i < gss::gnss::kNumSystems; ++i) {
    if (!kepler[i]) continue;
    o << (first ? "" : ", ") << gss::gnss::systemLetter(gss::gnss::GnssSystem(i)) << " " << kepler[i];
    first = false;
  }
  o << "), " << nav.glonass.size() << " GLONASS ephemerides\n";
  char buf[256];
  const auto& io = nav.iono;
  if (io.hasGpsKlobuchar) {
    std::snprintf(buf, sizeof buf, "  GPS Klobuchar alpha %.4e %.4e %.4e %.4e beta %.4e %.4e %.4e %.4e\n", io.gpsAlpha[0],
                  io.gpsAlpha[1], io.gpsAlpha[2], io.gpsAlpha[3], io.gpsBeta[0], io.gpsBeta[1], io.gpsBeta[2], io.gpsBeta[3]);
    o << buf;
  }
  if (io.hasGalileoNequick) {
    std::snprintf(buf, sizeof buf, "  Galileo NeQuick ai %.4e %.4e %.4e\n", io.galileoAi[0], io.galileoAi[1], io.galileoAi[2]);
    o << buf;
  }
  for (const auto& c : nav.timeCorrections) {
    std::snprintf(buf, sizeof buf, "  time correction %s a0 %.10e s a1 %.10e s/s ref week %d tow %.0f s\n", c.type.c_str(),
                  c.a0_s, c.a1_sps, c.refWeek, c.refTow_s);
    o << buf;
  }
  if (nav.leapSeconds >= 0) o << "  leap seconds " << nav.leapSeconds << "\n";
  o << "\n sat msg  toe (GPST)               toc (GPST)               IODE  health sqrtA      e\n";
  for (const auto& e : nav.kepler) {
    std::snprintf(buf, sizeof buf, " %s %3d  %s  %s %5.0f %6d %10.4f %.6f\n", e.sat.toString().c_str(), int(e.message),
                  e.toe.toString(0).c_str(), e.toc.toString(0).c_str(), e.iode, e.health, e.sqrtA_sqrtm, e.e);
    o << buf;
  }
  o << "\n sat  toe (GPST)           k  health  x_km         y_km         z_km\n";
  for (const auto& e : nav.glonass) {
    std::snprintf(buf, sizeof buf, " %s  %s %2d %6d %12.4f %12.4f %12.4f\n", e.sat.toString().c_str(), e.toe.toString(0).c_str(),
                  e.frequencyChannel, e.health, e.pos_m.x() / 1e3, e.pos_m.y() / 1e3, e.pos_m.z() / 1e3);
    o << buf;
  }
}

}  // namespace gss::obs
