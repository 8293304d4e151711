// RINEX -> rawlog -> objects keeps every observation value, flag and header field on every shared
// dataset; rawlog-edit (with our plugin) sees every object; rawlog -> RINEX 3.04 reads back equal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/obs/gnss_rawlog.h"
#include "obs_test_objects.h"
#include "test_paths.h"

namespace {

using namespace gss::test;
using gss::gnss::ObservationEpoch;
using gss::gnss::RinexObsReader;
using gss::obs::StationRole;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitizedBuild = true;
#else
constexpr bool kSanitizedBuild = false;
#endif

struct Dataset {
  const char* name;
  const char* rover;
  const char* base;
  std::vector<const char*> nav;
};

const Dataset kDatasets[] = {
    {"nagoya", "static-1m-nagoya-2024/rover.obs", "static-1m-nagoya-2024/base.obs", {"static-1m-nagoya-2024/base.nav"}},
    {"fujisawa_static", "static-5km-fujisawa-2021/SEPT078M1.21O", "static-5km-fujisawa-2021/3034078M1.21O",
     {"static-5km-fujisawa-2021/SEPT078M.21P"}},
    {"fujisawa_kinematic", "kinematic-5km-fujisawa-2021/SEPT265G.21O", "kinematic-5km-fujisawa-2021/3034265G.21O",
     {"kinematic-5km-fujisawa-2021/SEPT2650.21P"}},
    {"geonet", "static-3km-geonet-2005/07590920.05o", "static-3km-geonet-2005/30400920.05o",
     {"static-3km-geonet-2005/07590920.05n", "static-3km-geonet-2005/30400920.05n"}},
    {"spirent", "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs",
     "sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs",
     {"sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N", "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L"}},
};

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gss_obs_ds_" + std::to_string(::getpid()) + "_" + name)).string();
}

/** A RINEX stream compared in step with the rawlog's epochs of one station. */
struct Expected {
  RinexObsReader reader;
  ObservationEpoch epoch;
  bool has = false;
  std::size_t count = 0;
  explicit Expected(const std::string& path) : reader(path) { has = reader.next(epoch); }
};

/** Removes a file or folder at scope exit, also when an assertion returns early. */
struct RemoveAtExit {
  std::string path;
  ~RemoveAtExit() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

std::string runAndCapture(const std::string& command, int& status) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  status = pclose(p);
  return out;
}

class RawlogDataset : public ::testing::TestWithParam<Dataset> {};

TEST_P(RawlogDataset, RinexToRawlogKeepsEverything) {
  const Dataset& d = GetParam();
  GSS_REQUIRE_DATASET(rover, d.rover);
  GSS_REQUIRE_DATASET(base, d.base);
  std::vector<std::string> nav;
  for (const char* n : d.nav) {
    GSS_REQUIRE_DATASET(p, n);
    nav.push_back(p);
  }
  const std::string out = tempPath(std::string(d.name) + ".rawlog");
  const RemoveAtExit cleanup{out};
  const auto summary = gss::obs::convertRinexToRawlog(rover, base, nav, out);

  Expected expRover(rover), expBase(base);
  gss::obs::GnssRawlogReader in(out);
  // Headers as the reader holds them at the first epoch (header events before it applied).
  ASSERT_TRUE(in.header(StationRole::Rover) && in.header(StationRole::Base));
  expectSameHeader(*in.header(StationRole::Rover), expRover.reader.header());
  expectSameHeader(*in.header(StationRole::Base), expBase.reader.header());
  gss::gnss::NavigationData expNav;
  for (const auto& p : nav) gss::gnss::readRinexNav(p, expNav);
  expectSameNav(in.navigation(), expNav);
  EXPECT_GT(in.navigation().kepler.size() + in.navigation().glonass.size(), 0u);

  gss::obs::GnssRawlogEpoch e;
  gss::gnss::GpsTime last;
  while (in.next(e)) {
    ASSERT_NE(e.role, StationRole::Other) << e.sensorLabel;
    Expected& x = e.role == StationRole::Rover ? expRover : expBase;
    ASSERT_TRUE(x.has) << d.name << ": extra " << e.sensorLabel << " epoch " << e.epoch.time.toString();
    expectSameEpoch(e.epoch, x.epoch);
    if (::testing::Test::HasFailure()) FAIL() << d.name << " " << e.sensorLabel << " epoch " << x.count;
    const auto& h = x.reader.header();
    EXPECT_EQ(e.hasApproxPosition, h.hasApproxPosition);
    EXPECT_EQ(e.approxPosition_m, h.approxPosition_m);
    EXPECT_EQ(e.antennaDeltaHen_m, h.antennaDeltaHen_m);
    if (e.epoch.flag != gss::gnss::EpochFlag::CycleSlipRecords) {
      EXPECT_GE(e.epoch.time, last) << "rover and base epochs must be merged in time order";
      last = e.epoch.time;
    }
    ++x.count;
    x.has = x.reader.next(x.epoch);
  }
  EXPECT_FALSE(expRover.has) << "rover epochs missing from the rawlog";
  EXPECT_FALSE(expBase.has) << "base epochs missing from the rawlog";
  EXPECT_EQ(summary.roverEpochs, expRover.count);
  EXPECT_EQ(summary.baseEpochs, expBase.count);
  EXPECT_EQ(in.objectsRead(), summary.objects);
  EXPECT_EQ(in.objectsSkipped(), 0u);
  EXPECT_GT(expRover.count, 50u);

  // rawlog-edit, with our library as plugin, must see every object and both sensors. (Not in
  // sanitizer builds: an ASan-instrumented plugin cannot be loaded into the uninstrumented tool.)
  if (kSanitizedBuild) return;
  const std::string plugin = binaryDir() + "/libgss_obs.so";
  int status = 0;
  const std::string info = runAndCapture("rawlog-edit -p " + plugin + " --info -i " + out + " 2>&1", status);
  EXPECT_EQ(status, 0) << info;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(info, m, std::regex("Overall number of objects\\s*:\\s*(\\d+)"))) << info;
  EXPECT_EQ(std::stoul(m[1]), summary.objects) << info;
  // Each station: its epochs plus its header object carry its label.
  ASSERT_TRUE(std::regex_search(info, m, std::regex("ROVER /\\s*(\\d+)"))) << info;
  EXPECT_EQ(std::stoul(m[1]), summary.roverEpochs + 1) << info;
  ASSERT_TRUE(std::regex_search(info, m, std::regex("BASE /\\s*(\\d+)"))) << info;
  EXPECT_EQ(std::stoul(m[1]), summary.baseEpochs + 1) << info;
}

// Rawlog -> RINEX 3.04 (through the RINEX writer) -> reader: the same epochs as the source.
TEST_P(RawlogDataset, RawlogToRinexReadsBackEqual) {
  const Dataset& d = GetParam();
  GSS_REQUIRE_DATASET(rover, d.rover);
  GSS_REQUIRE_DATASET(base, d.base);
  const std::string out = tempPath(std::string(d.name) + "_back.rawlog"), dir = tempPath(std::string(d.name) + "_rinex");
  const RemoveAtExit cleanOut{out}, cleanDir{dir};
  gss::obs::convertRinexToRawlog(rover, base, {}, out);
  gss::obs::ConvertSummary s;
  const auto paths = gss::obs::convertRawlogToRinex(out, dir, &s);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(s.valuesDropped, 0u);
  for (const auto& [src, written] : {std::pair{rover, dir + "/rover.obs"}, std::pair{base, dir + "/base.obs"}}) {
    Expected a(src), b(written);
    const auto &ha = a.reader.header(), &hb = b.reader.header();
    EXPECT_EQ(hb.markerName, ha.markerName);
    EXPECT_EQ(hb.receiverType, ha.receiverType);
    EXPECT_EQ(hb.antennaType, ha.antennaType);
    EXPECT_EQ(hb.approxPosition_m, ha.approxPosition_m);
    EXPECT_EQ(hb.antennaDeltaHen_m, ha.antennaDeltaHen_m);
    EXPECT_EQ(hb.glonassChannels, ha.glonassChannels);
    for (int i = 0; i < gss::gnss::kNumSystems; ++i) {  // the writer writes the C, L, D, S types only
      std::vector<std::string> cdls;
      for (const auto& t : ha.obsTypes[i])
        if (std::string("CLDS").find(t[0]) != std::string::npos) cdls.push_back(t);
      EXPECT_EQ(hb.obsTypes[i], cdls) << written << " system " << i;
    }
    std::size_t n = 0;
    for (; a.has && b.has; ++n) {
      expectSameEpoch(b.epoch, a.epoch);
      if (::testing::Test::HasFailure()) FAIL() << written << " epoch " << n;
      a.has = a.reader.next(a.epoch);
      b.has = b.reader.next(b.epoch);
    }
    EXPECT_EQ(a.has, b.has) << written << ": epoch count differs after " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, RawlogDataset, ::testing::ValuesIn(kDatasets),
                         [](const auto& p) { return std::string(p.param.name); });

}  // namespace
