// The RTK layout of --sat-status (apps/gssrtk/sat_status_writer.cpp): one line's formatting, and
// what the writer makes of one hand-built filter epoch (reference, accepted, rejected, no DD).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "sat_status_writer.h"
#include "test_process.h"

namespace fs = std::filesystem;
using gss::app::RtkSatLine;
using gss::gnss::GnssSystem;
using gss::gnss::SatId;

namespace {

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("gss_satstat_" + std::to_string(::getpid()) + "_" + name)).string();
}

}  // namespace

TEST(RtkSatLine, FormatsEveryColumn) {
  RtkSatLine l;
  l.time = gss::gnss::GpsTime::fromWeekTow(2320, 116400.5);
  l.sat = SatId(GnssSystem::Galileo, 4);
  l.ref = SatId(GnssSystem::Galileo, 12);
  l.hasRef = true;
  l.used = 1;
  l.az_deg = 260.53321f;
  l.el_deg = 49.91113f;
  l.pass = 'B';
  l.q = 2;
  l.frq = 2;
  l.band = '7';
  l.phase = {0.00312f, 0.0093f, 1};
  l.code = {-1.25f, 2.7927f, -1};
  l.arc = 27;
  l.lock = 301;
  l.slip = 4;
  l.lli = 1;
  char buf[256];
  const std::size_t n = gss::app::formatRtkSatLine(l, buf, sizeof buf);
  EXPECT_EQ(std::string(buf, n),
            "2320,116400.500,E04,1,260.5332,49.9111,B,2,2,7,E12,0.0031,0.0093,1,-1.2500,2.7927,-1,27,301,4,1\n");
  // No DD: the reference is "-".
  l.hasRef = false;
  const std::size_t m = gss::app::formatRtkSatLine(l, buf, sizeof buf);
  EXPECT_NE(std::string(buf, m).find(",7,-,"), std::string::npos) << buf;
  // Fixed decimals: rounding half away from zero, no "-0.0000", carries into the integer part.
  l.phase = {-0.00004f, 0.99996f, 0};
  l.code = {-123.45678f, 0.f, 0};
  const std::string rounded(buf, gss::app::formatRtkSatLine(l, buf, sizeof buf));
  EXPECT_NE(rounded.find(",0.0000,1.0000,0,-123.4568,0.0000,0,"), std::string::npos) << rounded;
  // A short buffer truncates and says how much it holds.
  EXPECT_EQ(gss::app::formatRtkSatLine(l, buf, 10), 9u);
}

TEST(RtkSatStatusWriter, OneEpochReferenceAcceptedRejectedAndWithoutDd) {
  namespace rtk = gss::rtk;
  rtk::MeasurementStore store;
  store.numFrequencies = 1;
  rtk::SatelliteRecord sats[4];
  const SatId g01(GnssSystem::GPS, 1), g02(GnssSystem::GPS, 2), g03(GnssSystem::GPS, 3), g04(GnssSystem::GPS, 4);
  const SatId ids[4] = {g01, g02, g03, g04};
  for (int i = 0; i < 4; ++i) {
    sats[i].sat = ids[i];
    sats[i].el_rad = 0.5f;
    sats[i].az_rad = 1.0f;
    sats[i].slot[0].roverPhase_cyc = 1e7;
    sats[i].slot[0].roverCode_m = 2e7;
    sats[i].slot[0].basePhaseResidual_m = 1;
    sats[i].slot[0].baseCodeResidual_m = 1;
    sats[i].slot[0].arcId = uint32_t(i + 1);
  }
  sats[3].slot[0].roverPhase_cyc = gss::gnss::kNoValue;  // G04: code only, not in a DD
  sats[3].slot[0].arcId = 0;
  rtk::EpochRecord ep;
  ep.time = gss::gnss::GpsTime::fromWeekTow(2000, 10);
  store.append(ep, sats, sats + 4);

  rtk::FilterTrajectory t;
  for (int i = 0; i < 3; ++i) t.arcs.push_back({ids[i], 0, 1, 0, 5, 6, false});
  auto dd = [&](SatId sat, bool phase, bool rejected, float res) {
    rtk::DdRecord d;
    d.sat = sat;
    d.ref = g01;
    d.phase = phase;
    d.rejected = rejected;
    d.innovation_m = 9.5f;
    d.residual_m = rejected ? 0.f : res;
    d.sigma_m = phase ? 0.01f : 1.f;
    t.dds.push_back(d);
  };
  dd(g02, true, false, 0.002f);
  dd(g02, false, false, 0.5f);
  dd(g03, true, true, 0.f);   // phase rejected: the innovation is written
  dd(g03, false, true, 0.f);
  rtk::DdRecord doppler;  // Doppler rows do not appear
  doppler.sat = g03;
  doppler.ref = g01;
  doppler.phase = false;
  doppler.doppler = true;
  t.dds.push_back(doppler);
  rtk::TrajectoryEpoch te;
  te.time = ep.time;
  te.status = rtk::EpochStatus::Fixed;
  te.numDd = uint16_t(t.dds.size());

  const std::string path = tempPath("one.csv");
  {
    gss::app::SatStatusWriter w(path, gss::app::SatStatusLayout::Rtk);
    w.write(store, t, te);
    w.commit();
  }
  EXPECT_EQ(gss::test::readFile(path), std::string(gss::app::kRtkSatStatusHeader) +
                               "2000,10.000,G01,1,57.2958,28.6479,F,1,1,1,G01,0.0000,0.0000,1,0.0000,0.0000,1,1,0,0,0\n"
                               "2000,10.000,G02,1,57.2958,28.6479,F,1,1,1,G01,0.0020,0.0100,1,0.5000,1.0000,1,2,0,0,0\n"
                               "2000,10.000,G03,-1,57.2958,28.6479,F,1,1,1,G01,9.5000,0.0100,-1,9.5000,1.0000,-1,3,0,0,0\n"
                               "2000,10.000,G04,0,57.2958,28.6479,F,1,1,1,-,0.0000,0.0000,0,0.0000,0.0000,0,0,0,0,0\n");
  fs::remove(path);

  // Not committed: neither the file nor its temporary stays.
  const std::string dropped = tempPath("dropped.csv");
  {
    gss::app::SatStatusWriter w(dropped, gss::app::SatStatusLayout::Rtk);
    w.write(store, t, te);
  }
  EXPECT_FALSE(fs::exists(dropped));
  EXPECT_FALSE(fs::exists(dropped + ".tmp~"));
}
