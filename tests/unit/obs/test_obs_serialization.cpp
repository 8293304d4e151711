// Serialization of the gss::obs classes: round trips, the committed version-0 file, the MRPT
// timestamp convention, the text description, and clear errors on bad rawlogs.
#include <gtest/gtest.h>
#include <mrpt/system/datetime.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gss/gnss/error.h"
#include "gss/obs/rawlog_io.h"
#include "obs_test_objects.h"
#include "test_paths.h"

namespace {

using namespace gss::test;
using gss::obs::CObservationGnssHeader;
using gss::obs::CObservationGnssNav;
using gss::obs::CObservationGnssRaw;

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gss_obs_" + std::to_string(::getpid()) + "_" + name)).string();
}

std::string v0FilePath() { return sourceDir() + "/tests/data/obs/gnss_objects_v0.rawlog"; }

/** The objects of the version-0 file, in file order. */
void writeReferenceObjects(const std::string& path) {
  gss::obs::RawlogWriter w(path, 9);
  w.write(makeHeader());
  w.write(makeNav());
  w.write(makeRoverEpoch());
  w.close();
}

template <class T>
std::shared_ptr<T> nextAs(gss::obs::RawlogReader& r) {
  auto o = r.next();
  EXPECT_TRUE(o) << "missing object " << r.objectsRead() + 1;
  auto p = std::dynamic_pointer_cast<T>(o);
  EXPECT_TRUE(p) << "object " << r.objectsRead() << " has another class";
  return p;
}

void expectReferenceObjects(const std::string& path) {
  gss::obs::RawlogReader r(path);
  const auto h = nextAs<CObservationGnssHeader>(r);
  const auto n = nextAs<CObservationGnssNav>(r);
  const auto o = nextAs<CObservationGnssRaw>(r);
  ASSERT_TRUE(h && n && o);
  EXPECT_EQ(r.next(), nullptr);
  EXPECT_EQ(r.objectsRead(), 3u);
  const auto h0 = makeHeader();
  EXPECT_EQ(h->sensorLabel, "ROVER");
  EXPECT_EQ(h->timestamp, h0.timestamp);
  expectSameHeader(h->header, h0.header);
  const auto n0 = makeNav();
  EXPECT_EQ(n->sensorLabel, "NAV");
  EXPECT_EQ(n->timestamp, n0.timestamp);
  expectSameNav(n->nav, n0.nav);
  const auto o0 = makeRoverEpoch();
  EXPECT_EQ(o->sensorLabel, "ROVER");
  EXPECT_EQ(o->timestamp, o0.timestamp);
  EXPECT_EQ(o->hasApproxPosition, true);
  EXPECT_EQ(o->approxPosition_m, o0.approxPosition_m);
  EXPECT_EQ(o->antennaDeltaHen(), o0.antennaDeltaHen());
  expectSameEpoch(o->epoch, o0.epoch);
}

TEST(ObsSerialization, RoundTripKeepsEveryValue) {
  const std::string path = tempPath("roundtrip.rawlog");
  writeReferenceObjects(path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  expectReferenceObjects(path);
  std::filesystem::remove(path);
}

// Written once by DISABLED_WriteVersion0File (from the literal values of obs_test_objects.h) and
// committed: every later build must read it back to the same values.
TEST(ObsSerialization, Version0FileReadsBackToTheSameValues) {
  ASSERT_TRUE(std::filesystem::exists(v0FilePath())) << v0FilePath();
  expectReferenceObjects(v0FilePath());
}

TEST(ObsSerialization, DISABLED_WriteVersion0File) { writeReferenceObjects(v0FilePath()); }

TEST(ObsSerialization, WriterWithoutCloseLeavesNoFile) {
  const std::string path = tempPath("unclosed.rawlog");
  {
    gss::obs::RawlogWriter w(path);
    w.write(makeRoverEpoch());
    EXPECT_TRUE(std::filesystem::exists(path + ".tmp"));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

// MRPT timestamps are UTC: GPST minus the leap seconds (18 s since 2017, 13 s in 2005, per IERS
// Bulletin C), compared with MRPT's own calendar -> TTimeStamp conversion.
TEST(ObsSerialization, TimestampIsUtcFromGpst) {
  mrpt::system::TTimeParts p;
  p.year = 2024, p.month = 6, p.day = 24, p.hour = 8, p.minute = 19, p.second = 42.1234567;
  const auto expected = mrpt::system::buildTimestampFromParts(p);
  const auto o = makeRoverEpoch();  // 2024-06-24 08:20:00.1234567 GPST
  EXPECT_LE(std::abs((o.timestamp - expected).count()), 1) << "in 100 ns ticks";
  p.year = 2005, p.month = 4, p.day = 1, p.hour = 23, p.minute = 59, p.second = 47.0;
  const auto t2005 = gss::obs::gpstToMrptTimestamp(gss::gnss::GpsTime::fromCalendar({2005, 4, 2, 0, 0, 0.0}));
  EXPECT_EQ(t2005, mrpt::system::buildTimestampFromParts(p));
}

TEST(ObsSerialization, SensorPoseIsTheAntennaOffsetEastNorthUp) {
  const auto o = makeRoverEpoch();  // DELTA H/E/N = 1.5, 0.02, -0.03
  mrpt::poses::CPose3D pose;
  o.getSensorPose(pose);
  EXPECT_DOUBLE_EQ(pose.x(), 0.02);
  EXPECT_DOUBLE_EQ(pose.y(), -0.03);
  EXPECT_DOUBLE_EQ(pose.z(), 1.5);
  CObservationGnssHeader h = makeHeader();
  h.getSensorPose(pose);
  EXPECT_DOUBLE_EQ(pose.z(), 1.5);
}

TEST(ObsSerialization, DescriptionListsSatellitesSignalsAndValues) {
  std::ostringstream text;
  makeRoverEpoch().getDescriptionAsText(text);
  const std::string s = text.str();
  for (const char* expected : {"3 satellites (G 1, R 1, E 1), 4 signals", "week 2320", "tow 116400.1234567",
                               " G05 1C    21345678.123  112233445.567     -1234.567      45.25   0   7\n",
                               " G05 2W    21345680.456   87456321.891             -      38.50   1   6\n",
                               " R12 1C    19876543.210  106012345.678      2345.678      50.00   2   8 -3\n",
                               " E30 5Q    24681357.900              -             -          -   0   0\n",
                               "epoch flag 1", "Sensor label: 'ROVER'"})
    EXPECT_NE(s.find(expected), std::string::npos) << "missing '" << expected << "' in:\n" << s;
  std::ostringstream navText;
  makeNav().getDescriptionAsText(navText);
  EXPECT_NE(navText.str().find("2 Kepler ephemerides (G 1, E 1), 1 GLONASS ephemerides"), std::string::npos) << navText.str();
}

// ---- bad rawlogs ------------------------------------------------------------------------------

std::string gunzip(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  std::string out;
  char buf[4096];
  for (int n; (n = gzread(f, buf, sizeof buf)) > 0;) out.append(buf, size_t(n));
  gzclose(f);
  return out;
}
void gzipTo(const std::string& path, const std::string& bytes) {
  gzFile f = gzopen(path.c_str(), "wb");
  gzwrite(f, bytes.data(), unsigned(bytes.size()));
  gzclose(f);
}

/** Reads to the end, returning the InputError's message ("" if none). */
std::string readAllError(const std::string& path, std::size_t* objects = nullptr) {
  try {
    gss::obs::RawlogReader r(path);
    while (r.next()) {
    }
    if (objects) *objects = r.objectsRead();
    return "";
  } catch (const gss::gnss::InputError& e) {
    return e.what();
  }
}

struct BadRawlog : ::testing::Test {
  std::string good = tempPath("good.rawlog"), bad = tempPath("bad.rawlog");
  std::string bytes;
  void SetUp() override {
    writeReferenceObjects(good);
    bytes = gunzip(good);
  }
  void TearDown() override {
    std::filesystem::remove(good);
    std::filesystem::remove(bad);
  }
  /** Offset of the last object (the epoch), found by its class name. */
  std::size_t epochOffset() const { return bytes.rfind("gss::obs::CObservationGnssRaw") - 1; }
};

TEST_F(BadRawlog, TruncatedObjectNamesTheObjectAndTheCount) {
  gzipTo(bad, bytes.substr(0, bytes.size() - 20));
  const std::string e = readAllError(bad);
  EXPECT_NE(e.find(bad + ": object 3: truncated file"), std::string::npos) << e;
  EXPECT_NE(e.find("2 objects were read before it"), std::string::npos) << e;
}

TEST_F(BadRawlog, CompressedStreamCutBetweenObjectsIsReported) {
  // Cut the gzip file itself: the decompressed data ends inside or between objects, but the
  // missing gzip trailer must never pass for a clean end.
  gzipTo(bad, bytes.substr(0, epochOffset()));  // 2 complete objects
  std::string z;
  {
    std::ifstream in(bad, std::ios::binary);
    z.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << z.substr(0, z.size() - 8);  // drop CRC + size
  const std::string e = readAllError(bad);
  EXPECT_NE(e.find("truncated file"), std::string::npos) << e;
  EXPECT_NE(e.find("2 complete objects"), std::string::npos) << e;
}

TEST_F(BadRawlog, UnknownClassNamesTheClassAndTheCount) {
  std::string b = bytes;
  const auto at = epochOffset() + 1;
  b.replace(at, 29, "gss::obs::CObservationGnssXyz");
  gzipTo(bad, b);
  const std::string e = readAllError(bad);
  EXPECT_NE(e.find("object 3: object of unknown class 'gss::obs::CObservationGnssXyz'"), std::string::npos) << e;
  EXPECT_NE(e.find("2 objects were read before it"), std::string::npos) << e;
}

TEST_F(BadRawlog, NewerClassVersionIsRefused) {
  std::string b = bytes;
  const auto versionAt = epochOffset() + 1 + 29;  // length byte, class name, then the version
  ASSERT_EQ(b[versionAt], 0);
  b[versionAt] = 1;
  gzipTo(bad, b);
  const std::string e = readAllError(bad);
  EXPECT_NE(e.find("object 3: object of a class version this build cannot read"), std::string::npos) << e;
}

TEST_F(BadRawlog, GarbageIsRefused) {
  std::string junk(3000, '\0');
  for (std::size_t i = 0; i < junk.size(); ++i) junk[i] = char((i * 2654435761u) >> 13);
  gzipTo(bad, bytes.substr(0, epochOffset()) + junk);
  const std::string e = readAllError(bad);
  EXPECT_NE(e.find("object 3: "), std::string::npos) << e;
  EXPECT_NE(e.find("2 objects were read before it"), std::string::npos) << e;
}

TEST_F(BadRawlog, CorruptedCountIsRefusedWithoutHugeAllocation) {
  std::string b = bytes;
  // The satellite count of the epoch: after class name, version, timestamp (8), label (2+5),
  // time (16), flag (1), clock (8), approx flag (1) + position (24), pose (48).
  const auto countAt = epochOffset() + 1 + 29 + 1 + 8 + 7 + 16 + 1 + 8 + 1 + 24 + 48;
  ASSERT_EQ(b[countAt], 3);
  b.replace(countAt, 4, std::string("\xff\xff\xff\x7f", 4));
  gzipTo(bad, b);
  const std::string e = readAllError(bad);
  EXPECT_NE(e.find("implausible satellite count"), std::string::npos) << e;
}

TEST_F(BadRawlog, MissingFileIsAnInputError) {
  EXPECT_NE(readAllError(tempPath("does-not-exist.rawlog")).find("cannot open rawlog"), std::string::npos);
}

TEST_F(BadRawlog, EmptyFileHasNoObjects) {
  gzipTo(bad, "");
  std::size_t n = 99;
  EXPECT_EQ(readAllError(bad, &n), "");
  EXPECT_EQ(n, 0u);
}

}  // namespace
