#pragma once
/** @file test_pos.h
 *  Reading solution files in integration tests: ours (RTKLIB .pos with GPST week / tow) and
 *  rnx2rtkp's (`-e`: calendar GPST), both keyed by GPST milliseconds; and `gssrtk eval` of a
 *  solution as a gtest expectation. One copy for every test instead of one per file. */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "gss/gnss/time.h"
#include "test_paths.h"
#include "test_process.h"

namespace gss::test {

struct PosEpoch {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();  ///< ECEF
  int q = 0;                                        ///< 1 fixed, 2 float, 5 single
};
using PosTrack = std::map<long long, PosEpoch>;  ///< key: GPST milliseconds

inline long long gpstKey_ms(const gnss::GpsTime& t) { return std::llround(t.toSecondsDouble() * 1000.0); }

/** Our .pos: "week tow x y z Q ...". */
inline PosTrack readGssPos(const std::string& path) {
  PosTrack t;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream in(line);
    int week = 0;
    double tow = 0;
    PosEpoch e;
    if (in >> week >> tow >> e.pos_m.x() >> e.pos_m.y() >> e.pos_m.z() >> e.q)
      t[gpstKey_ms(gnss::GpsTime::fromWeekTow(week, tow))] = e;
  }
  return t;
}

/** rnx2rtkp -e .pos: "yyyy/mm/dd hh:mm:ss.sss x y z Q ...". */
inline PosTrack readRtklibPos(const std::string& path) {
  PosTrack t;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    gnss::CalendarTime c;
    PosEpoch e;
    if (std::sscanf(line.c_str(), "%d/%d/%d %d:%d:%lf %lf %lf %lf %d", &c.year, &c.month, &c.day, &c.hour, &c.minute,
                    &c.second, &e.pos_m.x(), &e.pos_m.y(), &e.pos_m.z(), &e.q) == 10)
      t[gpstKey_ms(gnss::GpsTime::fromCalendar(c))] = e;
  }
  return t;
}

/** The simulator's truth CSV "gps_week,tow_s,x,y,z" ('#' comments): GPST ms -> ECEF. */
inline std::map<long long, Eigen::Vector3d> readTruthCsv(const std::string& path) {
  std::map<long long, Eigen::Vector3d> out;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    int w = 0;
    double tow = 0, x = 0, y = 0, z = 0;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf", &w, &tow, &x, &y, &z) == 5)
      out[gpstKey_ms(gnss::GpsTime::fromWeekTow(w, tow))] = Eigen::Vector3d(x, y, z);
  }
  return out;
}

/** `gssrtk eval` of `sol` against `truth` (the built CLI); a failed evaluation fails the test. */
inline EvalSummary evaluateSolution(const std::string& sol, const std::string& truth) {
  const EvalSummary e = evalAgainstTruth(gssrtkExe(), sol, truth);
  EXPECT_FALSE(std::isnan(e.fixPct)) << "gssrtk eval failed on " << sol;
  return e;
}

}  // namespace gss::test
