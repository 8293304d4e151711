// Solution writers: values computed by hand or taken from specs / rnx2rtkp output.
//  - NMEA checksums of the sentences quoted in public NMEA references (GGA *47, GST *6A);
//  - the llh .pos line equals an rnx2rtkp 2.4.3 line (static-3km-geonet-2005, first fixed epoch)
//    built from the same lat/lon/height and north/east/up covariance;
//  - CSV/TUM/pose of a point 100 m north of the origin (ENU = (0, 100, 0), latitude + 100 m / M);
//  - UTC = GPST - 18 s in 2024; KML/GeoJSON parsed back (tag/bracket balance, fields);
//  - NMEA written and read back; temporary files never left; NaN never written.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/line_reader.h"
#include "gss/io/csv_solution_writer.h"
#include "gss/io/geojson_writer.h"
#include "gss/io/kml_writer.h"
#include "gss/io/local_frame.h"
#include "gss/io/nmea.h"
#include "gss/io/nmea_reader.h"
#include "gss/io/nmea_writer.h"
#include "gss/io/pos_llh_writer.h"
#include "gss/io/pos_writer.h"
#include "gss/io/solution_eval.h"
#include "gss/io/solution_format.h"
#include "gss/io/solution_output_set.h"
#include "gss/io/tum_writer.h"

using namespace gss;
namespace fs = std::filesystem;

namespace {

std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string tempDir() {
  const fs::path d = fs::temp_directory_path() / ("gss_solution_writers_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d.string();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// 2024-06-24 08:20:00 GPST = week 2320, 116400 s; GPS - UTC = 18 s then.
const gnss::GpsTime kT0 = gnss::GpsTime::fromWeekTow(2320, 116400.0);
constexpr double kLat0_deg = 35.0, kLon0_deg = 137.0, kH0_m = 50.0;

Eigen::Vector3d originEcef() {
  return gnss::geodeticToEcef({kLat0_deg * gnss::kDegToRad, kLon0_deg * gnss::kDegToRad, kH0_m});
}

/** ECEF covariance whose east/north/up standard deviations at `ecef` are (se, sn, su). */
Eigen::Matrix3d ecefCovFromEnuSigmas(const Eigen::Vector3d& ecef, double se, double sn, double su) {
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(ecef));
  const Eigen::Vector3d d(se * se, sn * sn, su * su);
  return R.transpose() * d.asDiagonal() * R;
}

/** A record `north_m` north of the origin (along the tangent plane), sigmas 0.01/0.02/0.03 m. */
io::PosRecord northRecord(double north_m, io::SolutionQuality q = io::SolutionQuality::Fix, double dt_s = 0.0) {
  const io::LocalFrame f(originEcef());
  io::PosRecord r;
  r.time = kT0 + dt_s;
  r.position_m = originEcef() + f.rotation().transpose() * Eigen::Vector3d(0.0, north_m, 0.0);
  r.covariance_m2 = ecefCovFromEnuSigmas(r.position_m, 0.01, 0.02, 0.03);
  r.quality = q;
  r.numSatellites = 17;
  r.ratio = 12.3;
  r.age_s = 1.0;
  return r;
}

io::SolutionMeta metaWithOrigin() {
  io::SolutionMeta m;
  m.program = "gssrtk test";
  m.mode = "kinematic";
  m.inputFiles = {"rover.obs"};
  m.origin_ecef_m = originEcef();
  m.originSource = "base position";
  return m;
}

io::PosRecord nanRecord() {
  io::PosRecord r = northRecord(5.0);
  r.covariance_m2(1, 1) = std::nan("");
  return r;
}

/** Writes `records` with a writer of `format` to `name` in the temp folder; returns the text. */
std::string writeWith(io::SolutionFormat format, const std::string& name, const std::vector<io::PosRecord>& records,
                      std::size_t* rejected = nullptr) {
  const std::string path = tempDir() + "/" + name;
  fs::remove(path);
  auto w = io::makeSolutionWriter(format, path);
  w->writeHeader(metaWithOrigin());
  for (const auto& r : records) w->write(r);
  EXPECT_FALSE(fs::exists(path)) << "the final name appears only on commit";
  w->commit();
  if (rejected) *rejected = w->recordsRejected();
  EXPECT_FALSE(fs::exists(path + ".tmp~"));
  return readAll(path);
}

/** Meridian radius of curvature M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 (WGS-84). */
double meridianRadius_m(double lat_rad) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double s = std::sin(lat_rad);
  return a * (1.0 - e2) / std::pow(1.0 - e2 * s * s, 1.5);
}

}  // namespace

// ---- NMEA pieces -----------------------------------------------------------------------------------

TEST(Nmea, ChecksumsOfPublishedExampleSentences) {
  const std::string gga = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
  EXPECT_EQ(io::nmea::checksum(gga.data(), gga.size()), 0x47u);
  std::string framed;
  io::nmea::appendSentence(gga, framed);
  EXPECT_EQ(framed, "$" + gga + "*47\r\n");
  const std::string gst = "GPGST,172814.0,0.006,0.023,0.020,273.6,0.023,0.020,0.031";
  EXPECT_EQ(io::nmea::checksum(gst.data(), gst.size()), 0x6Au);
  std::vector<std::string> f;
  bool ok = false;
  ASSERT_TRUE(io::nmea::splitSentence("$" + gga + "*47\r\n", f, ok));
  EXPECT_TRUE(ok);
  ASSERT_EQ(f.size(), 15u);
  EXPECT_EQ(f[0], "GPGGA");
  EXPECT_EQ(f[2], "4807.038");
  ASSERT_TRUE(io::nmea::splitSentence("$" + gga + "*48", f, ok));
  EXPECT_FALSE(ok) << "a wrong checksum is reported";
}

TEST(Nmea, LatitudeLongitudeInDegreesAndMinutes) {
  std::string s;
  io::nmea::appendLatitude(48.1173, s);  // 48 deg 7.038'
  EXPECT_EQ(s, "4807.0380000,N");
  s.clear();
  io::nmea::appendLongitude(-11.516666666667, s);  // 11 deg 31.000' W
  EXPECT_EQ(s, "01131.0000000,W");
  s.clear();
  io::nmea::appendLatitude(-35.999999999999, s);  // rounds to 36 deg 00.0000000', never 35 deg 60'
  EXPECT_EQ(s, "3600.0000000,S");
}

TEST(Nmea, QualityMapping) {
  EXPECT_EQ(io::nmea::ggaQuality(io::SolutionQuality::Fix), 4);
  EXPECT_EQ(io::nmea::ggaQuality(io::SolutionQuality::Float), 5);
  EXPECT_EQ(io::nmea::ggaQuality(io::SolutionQuality::Single), 1);
  EXPECT_EQ(io::nmea::ggaQuality(io::SolutionQuality::Dgps), 2);
  EXPECT_EQ(io::nmea::ggaQuality(io::SolutionQuality::None), 0);
}

TEST(Nmea, ErrorEllipseByHand) {
  // Cnn = 4, Cee = 1: major 2 m along north (0 deg), minor 1 m.
  auto e = io::nmea::errorEllipse(4.0, 1.0, 0.0);
  EXPECT_NEAR(e.semiMajor_m, 2.0, 1e-12);
  EXPECT_NEAR(e.semiMinor_m, 1.0, 1e-12);
  EXPECT_NEAR(e.orientation_deg, 0.0, 1e-9);
  e = io::nmea::errorEllipse(1.0, 4.0, 0.0);  // major along east
  EXPECT_NEAR(e.orientation_deg, 90.0, 1e-9);
  // [[2.5, 1.5], [1.5, 2.5]]: eigenvalues 4 and 1, major axis along (1, 1) = north-east, 45 deg.
  e = io::nmea::errorEllipse(2.5, 2.5, 1.5);
  EXPECT_NEAR(e.semiMajor_m, 2.0, 1e-12);
  EXPECT_NEAR(e.semiMinor_m, 1.0, 1e-12);
  EXPECT_NEAR(e.orientation_deg, 45.0, 1e-9);
  e = io::nmea::errorEllipse(2.5, 2.5, -1.5);  // along north-west = 135 deg
  EXPECT_NEAR(e.orientation_deg, 135.0, 1e-9);
}

// ---- time ------------------------------------------------------------------------------------------

TEST(SolutionTime, UtcFromGpstWithLeapSeconds) {
  EXPECT_EQ(io::utcIso8601(kT0, 3), "2024-06-24T08:19:42.000Z");
  EXPECT_EQ(io::utcIso8601(kT0 + 0.9996, 3), "2024-06-24T08:19:43.000Z");  // rounds into the next second
  EXPECT_EQ(io::utcIso8601(kT0 - 0.25, 0), "2024-06-24T08:19:42Z");
  EXPECT_DOUBLE_EQ(io::unixTimeUtc_s(kT0), 1719217182.0);  // date -u -d 2024-06-24T08:19:42Z +%s
  // 1980-01-06 00:00:00 GPST = UTC (no leap seconds yet) = POSIX 315964800.
  EXPECT_DOUBLE_EQ(io::unixTimeUtc_s(gnss::GpsTime::fromSeconds(0)), 315964800.0);
  const io::WeekTow w = io::roundedWeekTow(gnss::GpsTime::fromWeekTow(2320, 604799.9996), 3);
  EXPECT_EQ(w.week, 2321);
  EXPECT_DOUBLE_EQ(w.tow_s, 0.0);
}

// ---- RTKLIB .pos, llh ------------------------------------------------------------------------------

TEST(PosLlhWriter, LineEqualsRnx2rtkpOutput) {
  // rnx2rtkp -p 2 -f 2 07590920.05o 30400920.05o 07590920.05n (RTKLIB 2.4.3 b34), first line:
  const std::string rtklib =
      "1316 518400.000   35.160872529  139.613836777    69.8714   1   7   0.0058   0.0044   0.0136   0.0022  "
      "-0.0047  -0.0055   0.00   24.9";
  const std::string rtklibCaption =
      "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  "
      "sdun(m) age(s)  ratio";
  io::PosRecord r;
  r.time = gnss::GpsTime::fromWeekTow(1316, 518400.0);
  r.position_m = gnss::geodeticToEcef({35.160872529 * gnss::kDegToRad, 139.613836777 * gnss::kDegToRad, 69.8714});
  // ENU covariance from the printed values: sdne = sign(c_ne) sqrt|c_ne| etc.
  const auto sq = [](double s) { return s < 0 ? -s * s : s * s; };
  Eigen::Matrix3d Cenu;
  Cenu << sq(0.0044), sq(0.0022), sq(-0.0047),  //
      sq(0.0022), sq(0.0058), sq(-0.0055),      //
      sq(-0.0047), sq(-0.0055), sq(0.0136);
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(r.position_m));
  r.covariance_m2 = R.transpose() * Cenu * R;
  r.quality = io::SolutionQuality::Fix;
  r.numSatellites = 7;
  r.ratio = 24.9;
  std::string line;
  ASSERT_TRUE(io::formatPosLlhRecord(r, line));
  EXPECT_EQ(line, rtklib);
  EXPECT_EQ(io::posLlhColumnCaption(), rtklibCaption);
}

TEST(PosLlhWriter, FileIsReadBackByOurPosReaderAtTheSamePoint) {
  const std::string text = writeWith(io::SolutionFormat::PosLlh, "a.llh.pos", {northRecord(0), northRecord(100)});
  EXPECT_NE(text.find("% (lat/lon/height=WGS84/ellipsoidal"), std::string::npos);
  gnss::MemoryLineReader in(text.data(), text.size(), "a.llh.pos");
  const auto epochs = io::readPos(in);
  ASSERT_EQ(epochs.size(), 2u);
  EXPECT_LT((epochs[1].position_m - northRecord(100).position_m).norm(), 2e-4);  // 1e-9 deg, 0.1 mm
  EXPECT_EQ(epochs[1].quality, 1);
  EXPECT_EQ(epochs[1].time, kT0);
}

// ---- CSV -------------------------------------------------------------------------------------------

TEST(CsvSolutionWriter, PointHundredMetresNorthOfTheOrigin) {
  const std::string text = writeWith(io::SolutionFormat::Csv, "a.csv", {northRecord(100.0)});
  const auto ls = lines(text);
  ASSERT_EQ(ls.size(), 5u);  // 3 comments, caption, 1 row
  EXPECT_EQ(ls[1].rfind("# origin: lat_deg=35.000000000 lon_deg=137.000000000 height_m=50.0000 ecef_m=", 0), 0u);
  EXPECT_NE(ls[1].find("(base position)"), std::string::npos);
  EXPECT_EQ(ls[3], io::csvSolutionCaption());
  const auto f = split(ls[4], ',');
  ASSERT_EQ(f.size(), 15u);
  EXPECT_EQ(f[0], "2320");
  EXPECT_EQ(f[1], "116400.000");
  EXPECT_EQ(f[2], "2024-06-24T08:19:42.000Z");
  // 100 m along the meridian: dlat = 100 / (M + h); the tangent plane leaves the ellipsoid by
  // d^2 / 2R = 0.8 mm, so the height rises by that much.
  const double lat0 = kLat0_deg * gnss::kDegToRad;
  EXPECT_NEAR(std::stod(f[3]), kLat0_deg + 100.0 / (meridianRadius_m(lat0) + kH0_m) * gnss::kRadToDeg, 2e-8);
  EXPECT_NEAR(std::stod(f[4]), kLon0_deg, 1e-9);
  EXPECT_NEAR(std::stod(f[5]), kH0_m + 100.0 * 100.0 / (2.0 * 6371000.0), 2e-4);
  EXPECT_EQ(f[6], "0.0000");
  EXPECT_EQ(f[7], "100.0000");
  EXPECT_EQ(f[8], "0.0000");
  EXPECT_EQ(f[9], "0.0100");  // sde
  EXPECT_EQ(f[10], "0.0200");
  EXPECT_EQ(f[11], "0.0300");
  EXPECT_EQ(f[12], "1");
  EXPECT_EQ(f[13], "17");
  EXPECT_EQ(f[14], "12.3");
}

TEST(CsvSolutionWriter, HeaderWithoutOriginIsRefused) {
  io::CsvSolutionWriter w(tempDir() + "/no_origin.csv");
  io::SolutionMeta m = metaWithOrigin();
  m.origin_ecef_m.reset();
  EXPECT_THROW(w.writeHeader(m), std::invalid_argument);
}

// ---- TUM -------------------------------------------------------------------------------------------

TEST(TumWriter, EightSpaceSeparatedValuesInEnuWithGpsSeconds) {
  const std::string text = writeWith(io::SolutionFormat::Tum, "a.tum", {northRecord(100.0), northRecord(0.0)});
  const auto ls = lines(text);
  ASSERT_EQ(ls.size(), 5u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(ls[std::size_t(i)][0], '#');
  EXPECT_NE(ls[1].find("lat_deg=35.000000000"), std::string::npos);
  // evo reads rows with csv delimiter ' ': exactly 8 fields, no empty one, no trailing space.
  const auto f = split(ls[3], ' ');
  ASSERT_EQ(f.size(), 8u);
  EXPECT_EQ(f[0], "1403252400.000000");  // GPS seconds of 2024-06-24 08:20:00 GPST
  EXPECT_EQ(f[1], "0.0000");
  EXPECT_EQ(f[2], "100.0000");
  EXPECT_EQ(f[3], "0.0000");
  EXPECT_EQ(f[4] + f[5] + f[6] + f[7], "0001");
  EXPECT_EQ(ls[4], "1403252400.000000 0.0000 0.0000 0.0000 0 0 0 1");
}

// ---- KML -------------------------------------------------------------------------------------------

namespace {
/** Checks that every <tag> is closed in order (no attributes parsing needed); returns the number of
 *  elements named `name`. */
int balancedTags(const std::string& xml, const std::string& name, std::string& error) {
  std::vector<std::string> stack;
  int count = 0;
  for (std::size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) {
      error = "unterminated tag";
      return -1;
    }
    std::string tag = xml.substr(at + 1, end - at - 1);
    if (tag.empty() || tag[0] == '?' || tag.back() == '/') continue;
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) {
        error = "unbalanced </" + tag.substr(1) + ">";
        return -1;
      }
      stack.pop_back();
      continue;
    }
    tag = tag.substr(0, tag.find(' '));
    if (tag == name) ++count;
    stack.push_back(tag);
  }
  if (!stack.empty()) error = "unclosed <" + stack.back() + ">";
  return count;
}
}  // namespace

TEST(KmlWriter, WellFormedPointsColouredByQualityAndATrack) {
  const std::string text = writeWith(io::SolutionFormat::Kml, "a.kml",
                                     {northRecord(0, io::SolutionQuality::Fix), northRecord(10, io::SolutionQuality::Float, 1),
                                      northRecord(20, io::SolutionQuality::Single, 2)});
  std::string error;
  EXPECT_EQ(balancedTags(text, "Placemark", error), 4) << "three points and the track";
  EXPECT_TRUE(error.empty()) << error;
  EXPECT_NE(text.find("<Style id=\"q1\"><IconStyle><color>ff00ff00</color>"), std::string::npos);  // fix green
  EXPECT_NE(text.find("<Style id=\"q2\"><IconStyle><color>ff00a5ff</color>"), std::string::npos);  // float orange
  EXPECT_NE(text.find("<Style id=\"q5\"><IconStyle><color>ff0000ff</color>"), std::string::npos);  // single red
  // The second point: float style, its UTC time, "lon,lat,h".
  const std::size_t second = text.find("<styleUrl>#q2</styleUrl>");
  ASSERT_NE(second, std::string::npos);
  EXPECT_NE(text.find("<when>2024-06-24T08:19:43.000Z</when>", second), std::string::npos);
  const std::size_t c = text.find("<coordinates>", second) + 13;
  const auto xyz = split(text.substr(c, text.find('<', c) - c), ',');
  ASSERT_EQ(xyz.size(), 3u);
  EXPECT_NEAR(std::stod(xyz[0]), kLon0_deg, 1e-9);  // longitude first
  EXPECT_NEAR(std::stod(xyz[1]), kLat0_deg + 10.0 / meridianRadius_m(kLat0_deg * gnss::kDegToRad) * gnss::kRadToDeg, 1e-8);
  EXPECT_NE(text.find("<LineString><tessellate>1</tessellate><coordinates>"), std::string::npos);
}

// ---- GeoJSON ---------------------------------------------------------------------------------------

TEST(GeoJsonWriter, FeatureCollectionWithLonLatOrderAndProperties) {
  const std::string text =
      writeWith(io::SolutionFormat::GeoJson, "a.geojson", {northRecord(0), northRecord(100, io::SolutionQuality::Float, 1)});
  // Brackets and braces balance outside strings.
  int braces = 0, brackets = 0;
  bool inString = false;
  for (char ch : text) {
    if (ch == '"') inString = !inString;
    if (inString) continue;
    braces += ch == '{' ? 1 : ch == '}' ? -1 : 0;
    brackets += ch == '[' ? 1 : ch == ']' ? -1 : 0;
    ASSERT_GE(braces, 0);
    ASSERT_GE(brackets, 0);
  }
  EXPECT_EQ(braces, 0);
  EXPECT_EQ(brackets, 0);
  EXPECT_FALSE(inString);
  EXPECT_EQ(text.rfind("{\"type\":\"FeatureCollection\",\"features\":[", 0), 0u);
  const std::size_t p = text.find("{\"type\":\"Point\",\"coordinates\":[");
  ASSERT_NE(p, std::string::npos);
  const std::size_t c = p + 31;
  const auto v = split(text.substr(c, text.find(']', c) - c), ',');
  ASSERT_EQ(v.size(), 3u);
  EXPECT_NEAR(std::stod(v[0]), kLon0_deg, 1e-9);  // RFC 7946: longitude, latitude, height
  EXPECT_NEAR(std::stod(v[1]), kLat0_deg, 1e-9);
  EXPECT_NEAR(std::stod(v[2]), kH0_m, 1e-4);
  EXPECT_NE(text.find("\"time\":\"2024-06-24T08:19:42.000Z\",\"gps_week\":2320,\"tow_s\":116400.000,\"q\":1,"
                      "\"quality\":\"fix\",\"ns\":17,\"sde_m\":0.0100,\"sdn_m\":0.0200,\"sdu_m\":0.0300,\"ratio\":12.3"),
            std::string::npos);
  EXPECT_NE(text.find("\"q\":2,\"quality\":\"float\""), std::string::npos);
  EXPECT_NE(text.find("{\"type\":\"LineString\",\"coordinates\":[["), std::string::npos);
  EXPECT_NE(text.find("\"epochs\":2"), std::string::npos);
}

TEST(GeoJsonWriter, SingleEpochHasNoLineString) {
  const std::string text = writeWith(io::SolutionFormat::GeoJson, "one.geojson", {northRecord(0)});
  EXPECT_EQ(text.find("LineString"), std::string::npos) << "RFC 7946: a LineString needs two positions";
}

// ---- NMEA file -------------------------------------------------------------------------------------

TEST(NmeaWriter, SentencesChecksummedAndReadBack) {
  const std::string text = writeWith(io::SolutionFormat::Nmea, "a.nmea",
                                     {northRecord(0, io::SolutionQuality::Fix), northRecord(10, io::SolutionQuality::Float, 1),
                                      northRecord(20, io::SolutionQuality::Single, 2)});
  const auto ls = lines(text);
  ASSERT_EQ(ls.size(), 9u);  // RMC, GGA, GST per epoch
  std::vector<std::string> f;
  for (const std::string& l : ls) {
    ASSERT_EQ(l.back(), '\r') << "NMEA lines end with CR LF";
    bool ok = false;
    ASSERT_TRUE(io::nmea::splitSentence(l, f, ok)) << l;
    EXPECT_TRUE(ok) << "checksum of " << l;
  }
  bool ok = false;
  io::nmea::splitSentence(ls[1], f, ok);
  ASSERT_EQ(f[0], "GPGGA");
  EXPECT_EQ(f[1], "081942.000");  // UTC
  EXPECT_EQ(f[2], "3500.0000000");
  EXPECT_EQ(f[3], "N");
  EXPECT_EQ(f[4], "13700.0000000");
  EXPECT_EQ(f[6], "4");
  EXPECT_EQ(f[7], "17");
  EXPECT_EQ(f[8], "") << "HDOP is left empty (not computed)";
  EXPECT_EQ(f[9], "50.0000");
  EXPECT_EQ(f[11], "0.000");
  io::nmea::splitSentence(ls[2], f, ok);
  ASSERT_EQ(f[0], "GPGST");
  EXPECT_EQ(f[3], "0.0200");  // semi-major = sigma north
  EXPECT_EQ(f[4], "0.0100");
  EXPECT_EQ(f[5], "0.0");  // along north
  EXPECT_EQ(f[6], "0.0200");
  EXPECT_EQ(f[7], "0.0100");
  EXPECT_EQ(f[8], "0.0300");
  io::nmea::splitSentence(ls[0], f, ok);
  ASSERT_EQ(f[0], "GPRMC");
  EXPECT_EQ(f[9], "240624");  // ddmmyy
  io::nmea::splitSentence(ls[4], f, ok);
  EXPECT_EQ(f[6], "5");  // float
  io::nmea::splitSentence(ls[7], f, ok);
  EXPECT_EQ(f[6], "1");  // single

  gnss::MemoryLineReader in(text.data(), text.size(), "a.nmea");
  gnss::WarningCounter w;
  const auto fixes = io::readNmea(in, std::nullopt, w);  // the dates come from RMC
  ASSERT_EQ(fixes.size(), 3u);
  EXPECT_EQ(w.total(), 0u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fixes[std::size_t(i)].time - (kT0 + i), 0.0, 1e-6);
    EXPECT_LT((fixes[std::size_t(i)].position_m - northRecord(10.0 * i).position_m).norm(), 1e-3);
  }
  EXPECT_EQ(fixes[0].ggaQuality, 4);
  EXPECT_EQ(fixes[1].ggaQuality, 5);
}

TEST(NmeaReader, DatesFromHintMidnightRolloverAndErrors) {
  const auto gga = [](const std::string& tod, int q) {
    std::string s;
    io::nmea::appendSentence("GNGGA," + tod + ",3500.0000000,N,13700.0000000,E," + std::to_string(q) +
                                 ",12,0.9,40.0000,M,10.0000,M,,",
                             s);
    return s;
  };
  // Around midnight UTC: the hint is 2024-06-23 23:59:59 UTC.
  const std::string text = gga("235959.000", 4) + gga("000000.000", 0) + "$GPGGA,bad*00\r\n" + gga("000001.000", 1);
  const gnss::GpsTime hint = gnss::utcToGpst({2024, 6, 23, 23, 59, 59.0});
  gnss::MemoryLineReader in(text.data(), text.size(), "t.nmea");
  gnss::WarningCounter w;
  const auto fixes = io::readNmea(in, hint, w);
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_NEAR(fixes[1].time - fixes[0].time, 2.0, 1e-9) << "00:00:01 is on the next day";
  EXPECT_EQ(fixes[0].time, hint);
  EXPECT_EQ(w.total(), 2u) << "quality 0 and a bad checksum are skipped and counted";
  // Height = altitude + geoid separation.
  EXPECT_NEAR(gnss::ecefToGeodetic(fixes[0].position_m).height_m, 50.0, 1e-6);

  gnss::MemoryLineReader noDate(text.data(), text.size(), "t.nmea");
  try {
    io::readNmea(noDate, std::nullopt, w);
    FAIL() << "a GGA without any date is an input error";
  } catch (const gnss::InputError& e) {
    EXPECT_EQ(e.line(), 1u);
  }
}

TEST(NmeaReader, TruthSeriesFromNmea) {
  std::vector<std::pair<gnss::GpsTime, Eigen::Vector3d>> s = {{kT0, originEcef()}, {kT0 + 1.0, originEcef()}};
  const auto t = io::TruthTrajectory::fromSeries(s, "x.nmea");
  EXPECT_FALSE(t.isStatic());
  EXPECT_EQ(t.size(), 2u);
  std::swap(s[0], s[1]);
  EXPECT_THROW(io::TruthTrajectory::fromSeries(s, "x.nmea"), gnss::InputError);
}

// ---- all writers: NaN, temporary files, output sets ------------------------------------------------

TEST(SolutionWriters, NonFiniteRecordsAreNeverWritten) {
  const io::SolutionFormat formats[] = {io::SolutionFormat::PosXyz, io::SolutionFormat::PosLlh, io::SolutionFormat::Csv,
                                        io::SolutionFormat::Tum,    io::SolutionFormat::Kml,    io::SolutionFormat::GeoJson,
                                        io::SolutionFormat::Nmea};
  for (io::SolutionFormat f : formats) {
    std::size_t rejected = 0;
    io::PosRecord centre = northRecord(0);
    centre.position_m.setZero();  // the Earth's centre: no latitude
    const std::string text = writeWith(f, std::string("nan.") + io::toString(f), {nanRecord(), northRecord(1), centre}, &rejected);
    EXPECT_EQ(rejected, 2u) << io::toString(f);
    EXPECT_EQ(text.find("nan"), std::string::npos) << io::toString(f);
    EXPECT_EQ(text.find("inf"), std::string::npos) << io::toString(f);
  }
}

TEST(SolutionWriters, NothingLeftWithoutCommit) {
  const std::string path = tempDir() + "/abandoned.kml";
  {
    auto w = io::makeSolutionWriter(io::SolutionFormat::Kml, path);
    w->writeHeader(metaWithOrigin());
    w->write(northRecord(0));
    EXPECT_TRUE(fs::exists(path + ".tmp~"));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp~"));
}

TEST(SolutionOutputSet, AllOutputsFromTheSameRecordsOriginDefaultsToFirstSolution) {
  const std::string a = tempDir() + "/set.csv", b = tempDir() + "/set.tum";
  io::SolutionOutputSet set;
  set.add(io::makeSolutionWriter(io::SolutionFormat::Csv, a));
  set.add(io::makeSolutionWriter(io::SolutionFormat::Tum, b));
  io::SolutionMeta m = metaWithOrigin();
  m.origin_ecef_m.reset();
  set.setMeta(m);
  EXPECT_FALSE(set.write(nanRecord()));
  EXPECT_TRUE(set.write(northRecord(30)));
  EXPECT_TRUE(set.write(northRecord(130, io::SolutionQuality::Float, 1)));
  set.commitAll();
  EXPECT_EQ(set.recordsWritten(), 2u);
  const auto csv = lines(readAll(a)), tum = lines(readAll(b));
  ASSERT_EQ(csv.size(), 6u);
  EXPECT_NE(csv[1].find("(first solution)"), std::string::npos);
  // 100 m north of the first solution: along the old frame's north, so within 1 mm in the new frame.
  EXPECT_NEAR(std::stod(split(csv[5], ',')[7]), 100.0, 1e-3);
  ASSERT_EQ(tum.size(), 5u);
  const auto f = split(tum[4], ' ');
  ASSERT_EQ(f.size(), 8u);
  EXPECT_EQ(f[0], "1403252401.000000");
  EXPECT_NEAR(std::stod(f[2]), 100.0, 1e-3);
  EXPECT_NEAR(std::stod(f[3]), 0.0, 1e-3);
}

TEST(SolutionOutputSet, FailedPublishLeavesNoOutputAtAll) {
  const std::string a = tempDir() + "/ok.pos", b = tempDir() + "/blocked.kml";
  fs::remove(a);
  fs::create_directories(b + "/x");  // a non-empty directory under the final name: rename fails
  {
    io::SolutionOutputSet set;
    set.add(io::makeSolutionWriter(io::SolutionFormat::PosXyz, a));
    set.add(io::makeSolutionWriter(io::SolutionFormat::Kml, b));
    set.setMeta(metaWithOrigin());
    set.write(northRecord(0));
    EXPECT_THROW(set.commitAll(), gnss::InputError);
  }
  EXPECT_FALSE(fs::exists(a)) << "the output published before the failure is removed again";
  EXPECT_FALSE(fs::exists(a + ".tmp~"));
  EXPECT_FALSE(fs::exists(b + ".tmp~"));
  fs::remove_all(b);
}

TEST(SolutionFormat, ExtensionRulesAndNames) {
  using F = io::SolutionFormat;
  EXPECT_EQ(io::solutionFormatFromPath("out/rover.pos"), F::PosXyz);
  EXPECT_EQ(io::solutionFormatFromPath("rover.llh.pos"), F::PosLlh);
  EXPECT_EQ(io::solutionFormatFromPath("rover.LLH"), F::PosLlh);
  EXPECT_EQ(io::solutionFormatFromPath("rover.csv"), F::Csv);
  EXPECT_EQ(io::solutionFormatFromPath("rover.tum"), F::Tum);
  EXPECT_EQ(io::solutionFormatFromPath("rover.kml"), F::Kml);
  EXPECT_EQ(io::solutionFormatFromPath("rover.geojson"), F::GeoJson);
  EXPECT_EQ(io::solutionFormatFromPath("rover.nmea"), F::Nmea);
  EXPECT_EQ(io::solutionFormatFromPath("rover.rawlog"), F::Rawlog);
  EXPECT_EQ(io::solutionFormatFromPath("rover.pose3d.txt"), F::Pose3d);
  EXPECT_EQ(io::solutionFormatFromPath("rover.pose3d"), F::Pose3d);
  EXPECT_FALSE(io::solutionFormatFromPath("rover.txt"));
  EXPECT_FALSE(io::solutionFormatFromPath("rover.json"));
  EXPECT_FALSE(io::solutionFormatFromPath("dir/.pos"));
  EXPECT_EQ(io::solutionFormatFromName("xyz"), F::PosXyz);
  EXPECT_EQ(io::solutionFormatFromName("LLH"), F::PosLlh);
  EXPECT_FALSE(io::solutionFormatFromName("gpx"));
  EXPECT_TRUE(io::needsMrpt(F::Rawlog));
  EXPECT_FALSE(io::needsMrpt(F::Kml));
  EXPECT_THROW(io::makeSolutionWriter(F::Rawlog, tempDir() + "/x.rawlog"), std::invalid_argument);
}
