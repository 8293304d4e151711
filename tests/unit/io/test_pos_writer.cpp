#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "gss/gnss/error.h"
#include "gss/io/pos_writer.h"

using namespace gss;

namespace {
std::string readAll(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
std::string tempDir() {
  const auto d = std::filesystem::temp_directory_path() / ("gss_pos_writer_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

io::PosRecord sampleRecord() {
  // Values of an rnx2rtkp -p 0 -e line (static-1m-nagoya-2024, first epoch):
  // ... -3817692.0397   3562848.2965   3650171.3688   5  42   3.9675   4.3303   3.2607  -3.6108   3.1444  -2.9868   0.00    0.0
  io::PosRecord r;
  r.time = gnss::GpsTime::fromWeekTow(2320, 116400.0);
  r.position_m = {-3817692.0397, 3562848.2965, 3650171.3688};
  Eigen::Matrix3d C;
  C << 3.9675 * 3.9675, -3.6108 * 3.6108, -2.9868 * 2.9868,  //
      -3.6108 * 3.6108, 4.3303 * 4.3303, 3.1444 * 3.1444,    //
      -2.9868 * 2.9868, 3.1444 * 3.1444, 3.2607 * 3.2607;
  r.covariance_m2 = C;
  r.quality = io::SolutionQuality::Single;
  r.numSatellites = 42;
  return r;
}
}  // namespace

TEST(PosWriter, RecordMatchesRtklibColumnWidths) {
  std::string line;
  ASSERT_TRUE(io::formatPosRecord(sampleRecord(), line));
  EXPECT_EQ(line,
            "2320 116400.000  -3817692.0397   3562848.2965   3650171.3688   5  42   3.9675   4.3303   3.2607  -3.6108"
            "   3.1444  -2.9868   0.00    0.0");
}

TEST(PosWriter, CaptionIsAlignedWithTheColumns) {
  std::string line;
  ASSERT_TRUE(io::formatPosRecord(sampleRecord(), line));
  const std::string cap = io::posColumnCaption();
  ASSERT_EQ(cap.substr(0, 7), "%  GPST");
  // Every caption word ends in the same column as its field (right-aligned numbers).
  const auto endOf = [&](const std::string& word) { return cap.find(word) + word.size(); };
  EXPECT_EQ(endOf("x-ecef(m)"), std::string("2320 116400.000  -3817692.0397").size());
  EXPECT_EQ(endOf("ratio"), line.size());
  EXPECT_EQ(endOf("sdzx(m)"), line.size() - std::string("   0.00    0.0").size());
  EXPECT_EQ(endOf(" Q"), std::string("2320 116400.000  -3817692.0397   3562848.2965   3650171.3688   5").size());
}

TEST(PosWriter, WeekRolloverOnRounding) {
  io::PosRecord r = sampleRecord();
  r.time = gnss::GpsTime::fromWeekTow(2320, 604799.9996);
  std::string line;
  ASSERT_TRUE(io::formatPosRecord(r, line));
  EXPECT_EQ(line.substr(0, 15), "2321      0.000");
}

TEST(PosWriter, RejectsNonFiniteValues) {
  io::PosRecord r = sampleRecord();
  r.position_m.x() = std::nan("");
  std::string line;
  EXPECT_FALSE(io::formatPosRecord(r, line));
  r = sampleRecord();
  r.covariance_m2(1, 2) = INFINITY;
  EXPECT_FALSE(io::formatPosRecord(r, line));
}

TEST(PosWriter, WritesHeaderAndRecordsAndRenamesOnCommit) {
  const std::string path = tempDir() + "/out.pos";
  std::filesystem::remove(path);
  {
    io::PosWriter w(path);
    io::PosHeader h;
    h.program = "gssrtk test";
    h.inputFiles = {"rover.obs", "base.nav"};
    h.mode = "single";
    h.options = {"elev mask : 15.0 deg"};
    w.writeHeader(h);
    EXPECT_TRUE(w.write(sampleRecord()));
    io::PosRecord bad = sampleRecord();
    bad.position_m.y() = std::nan("");
    EXPECT_FALSE(w.write(bad));
    EXPECT_FALSE(std::filesystem::exists(path)) << "final name must appear only on commit";
    w.commit();
    EXPECT_EQ(w.recordsWritten(), 1u);
    EXPECT_EQ(w.recordsRejected(), 1u);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp~"));
  const std::string text = readAll(path);
  EXPECT_NE(text.find("% program   : gssrtk test\n"), std::string::npos);
  EXPECT_NE(text.find("% inp file  : rover.obs\n% inp file  : base.nav\n"), std::string::npos);
  EXPECT_NE(text.find(io::posColumnCaption() + "\n2320 116400.000"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  // Every non-comment line is a record.
  std::istringstream in(text);
  std::string line;
  int records = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '%') ++records;
  EXPECT_EQ(records, 1);
  std::filesystem::remove(path);
}

TEST(PosWriter, NothingLeftBehindWithoutCommit) {
  const std::string path = tempDir() + "/failed.pos";
  {
    io::PosWriter w(path);
    w.write(sampleRecord());
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp~"));
}

TEST(PosWriter, UnwritableDirectoryIsAnInputError) {
  try {
    io::PosWriter w("/nonexistent-dir-gss/x.pos");
    FAIL() << "expected InputError";
  } catch (const gnss::InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent-dir-gss/x.pos");
  }
}
