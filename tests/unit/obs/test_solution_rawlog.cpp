// MRPT solution outputs of the plugin, read back with MRPT itself: the rawlog of CObservationGPS
// (GGA fields, the ECEF position and covariance of TOPCON_PZS, UTC timestamps) and the
// CPose3DInterpolator text (loadFromTextFile skips the '#' origin lines; ENU of a point 100 m north).
#include <gtest/gtest.h>

#include <mrpt/core/Clock.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/obs/CObservationComment.h>
#include <mrpt/obs/CObservationGPS.h>
#include <mrpt/obs/gnss_messages_ascii_nmea.h>
#include <mrpt/obs/gnss_messages_topcon.h>
#include <mrpt/poses/CPose3DInterpolator.h>
#include <mrpt/serialization/CArchive.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/obs/rawlog_plugin.h"

using namespace gss;
namespace fs = std::filesystem;

namespace {

std::string tempDir() {
  const fs::path d = fs::temp_directory_path() / ("gss_solution_rawlog_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d.string();
}

// 2024-06-24 08:20:00 GPST = 08:19:42 UTC = POSIX 1719217182.
const gnss::GpsTime kT0 = gnss::GpsTime::fromWeekTow(2320, 116400.0);
constexpr double kUnixT0_s = 1719217182.0;
const gnss::Geodetic kOrigin{35.0 * gnss::kDegToRad, 137.0 * gnss::kDegToRad, 50.0};

/** A record `north_m` north of the origin along the tangent plane, ENU sigmas 0.01/0.02/0.03 m
 *  and an east-north covariance of 0.0001 m^2. */
io::PosRecord record(double north_m, io::SolutionQuality q, double dt_s) {
  const Eigen::Vector3d o = gnss::geodeticToEcef(kOrigin);
  const Eigen::Matrix3d R0 = gnss::ecefToEnuRotation(kOrigin);
  io::PosRecord r;
  r.time = kT0 + dt_s;
  r.position_m = o + R0.transpose() * Eigen::Vector3d(0.0, north_m, 0.0);
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(r.position_m));
  Eigen::Matrix3d Cenu;
  Cenu << 1e-4, 1e-4, 0, 1e-4, 4e-4, 0, 0, 0, 9e-4;
  r.covariance_m2 = R.transpose() * Cenu * R;
  r.quality = q;
  r.numSatellites = 21;
  return r;
}

io::SolutionMeta meta() {
  io::SolutionMeta m;
  m.program = "gssrtk test";
  m.mode = "kinematic";
  m.origin_ecef_m = gnss::geodeticToEcef(kOrigin);
  m.originSource = "base position";
  return m;
}

void writeAll(const std::string& kind, const std::string& path, const std::vector<io::PosRecord>& records) {
  const obs::RawlogPluginApi* api = gss_obs_rawlog_plugin_api();
  ASSERT_NE(api->openSolutionWriter, nullptr);
  auto w = api->openSolutionWriter(kind, path);
  w->writeHeader(meta());
  for (const auto& r : records) w->write(r);
  EXPECT_FALSE(fs::exists(path));
  w->commit();
  EXPECT_TRUE(fs::exists(path));
}

}  // namespace

TEST(SolutionRawlog, CObservationGpsWithGgaAndCovarianceReadBackByMrpt) {
  const std::string path = tempDir() + "/sol.rawlog";
  io::PosRecord bad = record(1, io::SolutionQuality::Fix, 0.5);
  bad.ratio = std::nan("");
  writeAll("rawlog", path,
           {record(0, io::SolutionQuality::Fix, 0), bad, record(100, io::SolutionQuality::Float, 1),
            record(200, io::SolutionQuality::Single, 2)});

  mrpt::io::CFileGZInputStream f(path);
  auto arch = mrpt::serialization::archiveFrom(f);
  std::vector<mrpt::serialization::CSerializable::Ptr> objects;
  try {
    for (;;) objects.push_back(arch.ReadObject());
  } catch (const mrpt::serialization::CExceptionEOF&) {
  }
  ASSERT_EQ(objects.size(), 4u) << "a comment, then 3 epochs (the NaN record is not written)";
  auto comment = std::dynamic_pointer_cast<mrpt::obs::CObservationComment>(objects[0]);
  ASSERT_TRUE(comment);
  EXPECT_NE(comment->text.find("lat_deg=35.000000000 lon_deg=137.000000000"), std::string::npos);

  const int expectedQuality[] = {4, 5, 1};
  for (int i = 0; i < 3; ++i) {
    auto gps = std::dynamic_pointer_cast<mrpt::obs::CObservationGPS>(objects[std::size_t(i) + 1]);
    ASSERT_TRUE(gps);
    EXPECT_EQ(gps->sensorLabel, "GNSS_SOLUTION");
    EXPECT_TRUE(gps->has_satellite_timestamp);
    EXPECT_NEAR(mrpt::Clock::toDouble(gps->timestamp), kUnixT0_s + i, 1e-6);
    ASSERT_TRUE(gps->hasMsgClass<mrpt::obs::gnss::Message_NMEA_GGA>());
    // MRPT's message structs are packed: compare copies (unary +), never references to their members.
    const auto& gga = gps->getMsgByClass<mrpt::obs::gnss::Message_NMEA_GGA>().fields;
    const gnss::Geodetic g = gnss::ecefToGeodetic(record(100.0 * i, io::SolutionQuality::Fix, 0).position_m);
    EXPECT_NEAR(+gga.latitude_degrees, g.lat_rad * gnss::kRadToDeg, 1e-12);
    EXPECT_NEAR(+gga.longitude_degrees, 137.0, 1e-12);
    EXPECT_NEAR(+gga.altitude_meters, g.height_m, 1e-9);
    EXPECT_EQ(+gga.geoidal_distance, 0.0);
    EXPECT_EQ(int(gga.fix_quality), expectedQuality[i]);
    EXPECT_EQ(+gga.satellitesUsed, 21u);
    EXPECT_EQ(+gga.UTCTime.hour, 8);
    EXPECT_EQ(+gga.UTCTime.minute, 19);
    EXPECT_NEAR(+gga.UTCTime.sec, 42.0 + i, 1e-9);
    ASSERT_TRUE(gps->hasMsgClass<mrpt::obs::gnss::Message_TOPCON_PZS>());
    const auto& pzs = gps->getMsgByClass<mrpt::obs::gnss::Message_TOPCON_PZS>();
    const io::PosRecord r = record(100.0 * i, io::SolutionQuality::Fix, 0);
    ASSERT_TRUE(pzs.hasCartesianPosVel);
    EXPECT_NEAR(+pzs.cartesian_x, r.position_m.x(), 1e-6);
    EXPECT_NEAR(+pzs.cartesian_y, r.position_m.y(), 1e-6);
    EXPECT_NEAR(+pzs.cartesian_z, r.position_m.z(), 1e-6);
    EXPECT_NEAR(+pzs.height_meters, g.height_m, 1e-9);
    ASSERT_TRUE(pzs.hasPosCov);
    // The ECEF covariance rotated back to east/north/up gives the ENU covariance that was written.
    Eigen::Matrix3d C;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) C(a, b) = double(pzs.pos_covariance(a, b));
    const Eigen::Matrix3d R = gnss::ecefToEnuRotation(g);
    const Eigen::Matrix3d Cenu = R * C * R.transpose();
    const double expected[3][3] = {{1e-4, 1e-4, 0}, {1e-4, 4e-4, 0}, {0, 0, 9e-4}};  // east, north, up
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(Cenu(a, b), expected[a][b], 1e-10) << a << b;
    EXPECT_EQ(float(pzs.pos_covariance(3, 3)), 0.0f);
  }
}

TEST(SolutionRawlog, Pose3dInterpolatorTextLoadsInMrpt) {
  const std::string path = tempDir() + "/sol.pose3d";
  writeAll("pose3d", path, {record(0, io::SolutionQuality::Fix, 0), record(100, io::SolutionQuality::Fix, 1)});
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first[0], '#');
  mrpt::poses::CPose3DInterpolator poses;
  ASSERT_TRUE(poses.loadFromTextFile(path));
  ASSERT_EQ(poses.size(), 2u);
  auto it = poses.begin();
  EXPECT_NEAR(mrpt::Clock::toDouble(it->first), kUnixT0_s, 1e-5);
  EXPECT_NEAR(it->second.x, 0.0, 1e-4);
  ++it;
  EXPECT_NEAR(mrpt::Clock::toDouble(it->first), kUnixT0_s + 1.0, 1e-5);
  EXPECT_NEAR(it->second.x, 0.0, 1e-4);
  EXPECT_NEAR(it->second.y, 100.0, 1e-4);
  EXPECT_NEAR(it->second.z, 0.0, 1e-4);
  EXPECT_EQ(it->second.yaw, 0.0);
}

TEST(SolutionRawlog, AbandonedWritersLeaveNothing) {
  const std::string dir = tempDir();
  for (const char* kind : {"rawlog", "pose3d"}) {
    const std::string path = dir + "/abandoned." + kind;
    {
      auto w = gss_obs_rawlog_plugin_api()->openSolutionWriter(kind, path);
      w->writeHeader(meta());
      w->write(record(0, io::SolutionQuality::Fix, 0));
    }
    EXPECT_FALSE(fs::exists(path)) << kind;
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find("abandoned"), std::string::npos) << e.path();
  EXPECT_THROW(gss_obs_rawlog_plugin_api()->openSolutionWriter("kml", dir + "/x.kml"), std::invalid_argument);
}
