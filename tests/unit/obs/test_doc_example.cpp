// Compiles and runs the reading example of doc/rawlog.md on a converted dataset.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "example_read_rawlog.cpp"
#include "gss/gnss/rinex_obs.h"
#include "gss/obs/gnss_rawlog.h"
#include "test_paths.h"

TEST(DocExample, ReadsEveryEpochOfAConvertedFile) {
  GSS_REQUIRE_DATASET(rover, "static-5km-fujisawa-2021/SEPT078M1.21O");
  GSS_REQUIRE_DATASET(base, "static-5km-fujisawa-2021/3034078M1.21O");
  GSS_REQUIRE_DATASET(nav, "static-5km-fujisawa-2021/SEPT078M.21P");
  const std::string out =
      (std::filesystem::temp_directory_path() / ("gss_doc_example_" + std::to_string(::getpid()) + ".rawlog")).string();
  const auto summary = gss::obs::convertRinexToRawlog(rover, base, {nav}, out);
  std::ostringstream text;
  const std::size_t epochs = printGnssEpochs(out, text);
  std::filesystem::remove(out);
  EXPECT_EQ(epochs, summary.roverEpochs + summary.baseEpochs);
  // The first rover line against the RINEX reader's first epoch.
  gss::gnss::RinexObsReader r(rover);
  gss::gnss::ObservationEpoch e;
  ASSERT_TRUE(r.next(e));
  std::ostringstream first;
  first << "ROVER " << e.time.toString(1) << " " << e.satellites.size() << " sats";
  EXPECT_NE(text.str().find(first.str()), std::string::npos) << text.str().substr(0, 400);
  EXPECT_NE(text.str().find("navigation: " + std::to_string(summary.keplerEphemerides) + " + "), std::string::npos);
}
