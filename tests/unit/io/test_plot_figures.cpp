// The figure builders of `gssrtk plot` (data only, no drawing): errors per axis and solution with
// breaks at outages, the track in ENU metres split by Q, Q bands merged over runs, and sky tracks
// computed from a real rover recording.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/line_reader.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/io/plot_figures.h"
#include "test_paths.h"

namespace {

using namespace gss;
using io::plot::Figure;

const gnss::GpsTime kT0 = gnss::GpsTime::fromWeekTow(2176, 3 * 86400.0 + 6 * 3600.0 + 1800.0);  // 06:30:00

std::size_t countNaN(const std::vector<double>& v) {
  std::size_t n = 0;
  for (double x : v) n += std::isnan(x);
  return n;
}

io::EpochError errorAt(double dt_s, double e, double n, double u) {
  io::EpochError x;
  x.time = kT0 + dt_s;
  x.quality = 1;
  x.enu_m = {e, n, u};
  return x;
}

TEST(PlotFigures, ErrorsFigureHasOnePanelPerAxisAndBreaksAtOutages) {
  io::plot::LabelledErrors a{"A", {}}, b{"B", {}};
  for (int k = 0; k < 10; ++k) a.errors.push_back(errorAt(k, 0.01 * k, -0.02 * k, 0.1));
  for (int k = 0; k < 10; ++k)
    if (k < 4 || k > 6) b.errors.push_back(errorAt(k, 1, 2, 3));  // an outage of 3 s
  const Figure f = io::plot::errorsFigure({a, b}, "ref", std::nullopt);
  ASSERT_EQ(f.panels.size(), 3u);
  EXPECT_TRUE(f.sharedX);
  for (int axis = 0; axis < 3; ++axis) {
    const io::plot::Panel& p = f.panels[std::size_t(axis)];
    ASSERT_EQ(p.series.size(), 2u);
    EXPECT_EQ(p.x.kind, io::plot::AxisKind::ClockTime);
    EXPECT_EQ(countNaN(p.series[0].y), 0u);
    EXPECT_EQ(countNaN(p.series[1].y), 1u);  // one break, no line across the outage
    EXPECT_DOUBLE_EQ(p.series[0].x.front(), 6 * 3600.0 + 1800.0);  // time of day [s]
    EXPECT_DOUBLE_EQ(p.series[1].y.front(), axis + 1.0);
  }
  EXPECT_DOUBLE_EQ(f.panels[1].series[0].y[5], -0.1);
  const io::plot::Colour c0 = f.panels[0].series[0].colour, c1 = f.panels[0].series[1].colour;
  EXPECT_FALSE(c0.r == c1.r && c0.g == c1.g && c0.b == c1.b);
  const Figure limited = io::plot::errorsFigure({a}, "ref", 0.5);
  ASSERT_TRUE(limited.panels[2].y.range);
  EXPECT_DOUBLE_EQ(limited.panels[2].y.range->lo, -0.5);
  EXPECT_DOUBLE_EQ(limited.panels[2].y.range->hi, 0.5);
}

TEST(PlotFigures, TrackIsInEnuMetresAndSplitByQuality) {
  const Eigen::Vector3d origin = gnss::geodeticToEcef({0.6, 2.4, 50.0});
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(origin));
  std::vector<io::SolutionEpoch> sol;
  for (int k = 0; k < 20; ++k) {
    io::SolutionEpoch e;
    e.time = kT0 + double(k < 10 ? k : k + 30);  // 30 s outage after the 10th epoch
    e.position_m = origin + R.transpose() * Eigen::Vector3d(3.0 * k, -1.0 * k, 0.5);
    e.quality = k % 4 == 0 ? 2 : 1;
    sol.push_back(e);
  }
  const Figure f = io::plot::trackFigure(sol, origin, "t");
  ASSERT_EQ(f.panels.size(), 1u);
  const io::plot::Panel& p = f.panels[0];
  EXPECT_TRUE(p.equalScale);
  ASSERT_EQ(p.series.size(), 3u);  // the grey path, then Fix and Float dots
  EXPECT_EQ(countNaN(p.series[0].x), 1u);
  EXPECT_NEAR(p.series[0].x[3], 9.0, 1e-6);
  EXPECT_NEAR(p.series[0].y[3], -3.0, 1e-6);
  EXPECT_EQ(p.series[1].x.size(), 15u);
  EXPECT_EQ(p.series[2].x.size(), 5u);
  EXPECT_EQ(p.series[1].label.rfind("Fix 15 (75.0 %)", 0), 0u) << p.series[1].label;
  EXPECT_EQ(p.series[2].label.rfind("Float 5 (25.0 %)", 0), 0u) << p.series[2].label;
  EXPECT_FALSE(p.series[1].line);
}

TEST(PlotFigures, TimelineMergesEqualQualityIntoBands) {
  std::vector<io::SolutionEpoch> sol;
  const int q[] = {1, 1, 1, 2, 2, 5, 1, 1};
  for (int k = 0; k < 8; ++k) {
    io::SolutionEpoch e;
    e.time = kT0 + double(k < 6 ? k : k + 20);  // outage before the last two
    e.position_m = {6.378e6, 0, 0};
    e.quality = q[k];
    e.numSatellites = 10 + k % 2;
    e.ratio = 2.5 * k;
    sol.push_back(e);
  }
  const Figure f = io::plot::timelineFigure(sol, "t");
  ASSERT_EQ(f.panels.size(), 3u);
  const auto& bands = f.panels[2].bands;
  ASSERT_EQ(bands.size(), 4u);  // 1 1 1 | 2 2 | 5 | (outage) 1 1
  EXPECT_DOUBLE_EQ(bands[0].x1 - bands[0].x0, 3.0);
  EXPECT_DOUBLE_EQ(bands[3].x1 - bands[3].x0, 2.0);
  EXPECT_EQ(bands[1].colour.r, io::plot::qualityColour(2).r);
  EXPECT_EQ(f.extraLegend.size(), 3u);  // Fix, Float, Single
  EXPECT_EQ(countNaN(f.panels[1].series[0].y), 1u);
  EXPECT_TRUE(f.panels[1].y.includeZero);
  EXPECT_DOUBLE_EQ(f.panels[0].y.minTickStep, 1.0);
}

TEST(PlotFigures, PosReaderKeepsTheRatioColumnForTheTimeline) {
  const std::string pos =
      "%  GPST          x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n"
      "2176 282600.000 -3959400.6310 3385704.5330 3667523.1110 1 17 0.0030 0.0030 0.0040 0.0010 0.0010 0.0010 0.00 12.5\n"
      "2176 282601.000 -3959400.6310 3385704.5330 3667523.1110 2 16 0.0030 0.0030 0.0040 0.0010 0.0010 0.0010 0.00 1.7\n"
      "2176 282602.000 -3959400.6310 3385704.5330 3667523.1110 5 9\n";  // short row: no ratio
  gnss::MemoryLineReader in(pos.data(), pos.size(), "t.pos");
  const std::vector<io::SolutionEpoch> rows = io::readPos(in);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[0].ratio, 12.5);
  EXPECT_DOUBLE_EQ(rows[1].ratio, 1.7);
  EXPECT_DOUBLE_EQ(rows[2].ratio, 0.0);
  const Figure f = io::plot::timelineFigure(rows, "t");
  EXPECT_DOUBLE_EQ(f.panels[1].series[0].y[1], 1.7);
  const std::string bad = "2176 282600.000 -3959400.6 3385704.5 3667523.1 1 17 0 0 0 0 0 0 0.00 x\n";
  gnss::MemoryLineReader badIn(bad.data(), bad.size(), "bad.pos");
  EXPECT_THROW(io::readPos(badIn), gnss::InputError);
}

TEST(PlotFigures, SkyTracksOfARealRover) {
  GSS_REQUIRE_DATASET(obs, "kinematic-5km-fujisawa-2021/SEPT265G.21O");
  GSS_REQUIRE_DATASET(navPath, "kinematic-5km-fujisawa-2021/SEPT2650.21P");
  const gnss::EphemerisStore eph(gnss::readRinexNav(navPath));
  gnss::RinexObsReader rover(obs);
  const std::vector<io::plot::SkyTrack> tracks = io::plot::skyTracks(rover, eph, 30.0);
  ASSERT_GE(tracks.size(), 15u);  // 18-20 satellites tracked
  std::set<gnss::GnssSystem> systems;
  for (const io::plot::SkyTrack& t : tracks) {
    systems.insert(t.sat.sys);
    ASSERT_FALSE(t.points.empty());
    EXPECT_LE(t.points.size(), 12u);  // 360 s every 30 s
    for (std::size_t i = 0; i < t.points.size(); ++i) {
      EXPECT_GT(t.points[i].el_deg, 0.0);
      EXPECT_LE(t.points[i].el_deg, 90.0);
      EXPECT_GE(t.points[i].az_deg, 0.0);
      EXPECT_LT(t.points[i].az_deg, 360.0);
      if (i) {
        EXPECT_GE(t.points[i].time - t.points[i - 1].time, 30.0 - 1e-6);
      }
    }
    // Satellites move slowly: under 1 deg of elevation per 30 s.
    if (t.points.size() > 1) {
      EXPECT_LT(std::fabs(t.points[1].el_deg - t.points[0].el_deg), 1.0);
    }
  }
  EXPECT_GE(systems.size(), 2u);  // GPS, Galileo, QZSS
  const Figure f = io::plot::skyFigure(tracks, "s");
  ASSERT_EQ(f.panels.size(), 1u);
  EXPECT_EQ(f.panels[0].kind, io::plot::PanelKind::Sky);
  EXPECT_EQ(f.panels[0].labels.size(), tracks.size());
}

}  // namespace
