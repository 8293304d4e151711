// ProgressMeter: silent for short stages, redraws a terminal line at most 5 times a second, prints
// plain lines at the interval otherwise, nothing when quiet, and a correct rate/ETA.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "progress_meter.h"

namespace {

using gss::app::ProgressMeter;

struct FakeTerm {
  double now = 100.0;
  std::vector<std::string> out;
  ProgressMeter::Clock clock() { return [this] { return now; }; }
  ProgressMeter::Sink sink() { return [this](const std::string& s) { out.push_back(s); }; }
};

TEST(ProgressMeter, FormatsPercentRateAndEta) {
  FakeTerm t;
  ProgressMeter m("forward", 2700, "epochs", ProgressMeter::Style::Plain, t.clock(), t.sink());
  // 1200 of 2700 in 2 s: 600 epochs/s, 1500 left -> 2.5 s -> "0:03" (rounded).
  EXPECT_EQ(m.format(1200, 2.0), "forward  44%  1200/2700 epochs  600 epochs/s  ETA 0:03");
  EXPECT_EQ(m.format(2700, 3.0), "forward 100%  2700/2700 epochs  900 epochs/s");
  ProgressMeter u("reading", 0, "epochs", ProgressMeter::Style::Plain, t.clock(), t.sink());
  EXPECT_EQ(u.format(5000, 2.0), "reading 5000 epochs  2500 epochs/s");
  ProgressMeter bar("graph", 10, "steps", ProgressMeter::Style::Terminal, t.clock(), t.sink());
  EXPECT_EQ(bar.format(5, 1.0).substr(0, 30), "graph [##########..........]  ");
  ProgressMeter longRun("fwd", 100000, "epochs", ProgressMeter::Style::Plain, t.clock(), t.sink());
  EXPECT_NE(longRun.format(10, 1.0).find("ETA 2:46:39"), std::string::npos);  // 99990 s
}

TEST(ProgressMeter, TerminalRedrawsInPlaceAtMostFiveTimesASecond) {
  FakeTerm t;
  {
    ProgressMeter m("forward", 1000, "epochs", ProgressMeter::Style::Terminal, t.clock(), t.sink());
    for (int i = 1; i <= 1000; ++i) {
      t.now += 0.001;  // 1 s in total
      m.update(std::size_t(i));
    }
    EXPECT_GE(t.out.size(), 4u);
    EXPECT_LE(t.out.size(), 5u);
    for (const std::string& s : t.out) EXPECT_EQ(s[0], '\r');
  }
  // The destructor blanks the line and returns the cursor.
  ASSERT_FALSE(t.out.empty());
  EXPECT_EQ(t.out.back().front(), '\r');
  EXPECT_EQ(t.out.back().back(), '\r');
  EXPECT_EQ(t.out.back().find_first_not_of(" \r"), std::string::npos);
}

TEST(ProgressMeter, ShortStagesAndQuietPrintNothing) {
  FakeTerm t;
  {
    ProgressMeter m("forward", 100, "epochs", ProgressMeter::Style::Plain, t.clock(), t.sink(), 10.0);
    for (int i = 1; i <= 100; ++i) {
      t.now += 0.01;
      m.update(std::size_t(i));
    }
  }
  EXPECT_TRUE(t.out.empty());
  {
    ProgressMeter q("forward", 100, "epochs", ProgressMeter::Style::Quiet, t.clock(), t.sink());
    t.now += 1000;
    q.update(50);
  }
  EXPECT_TRUE(t.out.empty());
}

TEST(ProgressMeter, PlainLinesAtTheIntervalThenTheFinalCount) {
  FakeTerm t;
  {
    ProgressMeter m("forward", 3000, "epochs", ProgressMeter::Style::Plain, t.clock(), t.sink(), 10.0);
    for (int i = 1; i <= 3000; ++i) {
      t.now += 0.01;  // 30 s in total: lines at 10 and 20 s (and 30 s), then the final count
      m.update(std::size_t(i));
    }
  }
  ASSERT_GE(t.out.size(), 3u);
  ASSERT_LE(t.out.size(), 4u);
  for (const std::string& s : t.out) EXPECT_EQ(s.back(), '\n');
  EXPECT_NE(t.out.back().find("3000/3000"), std::string::npos);
}

}  // namespace
