// `gssrtk demo`: runs end to end into a temporary folder, writes its files, prints one table row
// per solver with finite numbers, and is repeatable (fixed seed).
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "test_paths.h"
#include "test_process.h"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kModes = {"spp", "forward", "backward", "fbkf", "gss", "gss-window"};

using Result = gss::test::CommandResult;

Result run(const std::string& args) { return gss::test::runCommand(gss::test::gssrtkExe() + " " + args); }

std::string workDir(const std::string& name) { return gss::test::freshDir("gss_demo", name); }

std::string readAll(const std::string& path) { return gss::test::readFile(path); }

/** Table rows ("| name | ...") of a solver in `text`. */
std::vector<std::string> rowsOf(const std::string& text, const std::string& solver) {
  std::vector<std::string> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("| " + solver + " |", 0) == 0) rows.push_back(line);
  return rows;
}

/** Cells of a markdown row, trimmed. */
std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::istringstream in(row);
  std::string c;
  std::getline(in, c, '|');  // before the first bar
  while (std::getline(in, c, '|')) {
    const auto b = c.find_first_not_of(' '), e = c.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
  }
  return out;
}

bool containsNan(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s.find("nan") != std::string::npos;
}

}  // namespace

TEST(Demo, RunsEndToEndAndPrintsOneRowPerMode) {
  const std::string dir = workDir("default");
  const Result r = run("demo --out-dir " + dir);
  ASSERT_EQ(r.exitCode, 0) << r.output;

  for (const char* f : {"rover.obs", "base.obs", "nav.rnx", "truth.csv", "urban-canyon.ini", "demo-summary.md"})
    EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
  const std::string summary = readAll(dir + "/demo-summary.md");
  std::vector<std::string> solvers;
  for (const std::string& m : kModes) {
    EXPECT_GT(fs::file_size(fs::path(dir) / ("gssrtk-" + m + ".pos")), 1000u) << m;
    solvers.push_back("gssrtk " + m);
  }
  if (gss::test::haveRnx2rtkp()) {
    EXPECT_TRUE(fs::exists(fs::path(dir) / "rnx2rtkp-c.pos"));
    solvers.push_back("rnx2rtkp -c");
  }
  for (const std::string& s : solvers) {
    const auto printed = rowsOf(r.output, s), written = rowsOf(summary, s);
    ASSERT_EQ(printed.size(), 1u) << s << "\n" << r.output;
    ASSERT_EQ(written.size(), 1u) << s;
    EXPECT_EQ(printed[0], written[0]);
    // mode | epochs | fix % | H RMS | V RMS | 3-D 95th | wrong fixes | time: every cell a number.
    const auto c = cells(printed[0]);
    ASSERT_EQ(c.size(), 8u) << printed[0];
    int solved = 0, reference = 0;
    ASSERT_EQ(std::sscanf(c[1].c_str(), "%d/%d", &solved, &reference), 2) << printed[0];
    EXPECT_EQ(reference, 601) << "10 minutes at 1 Hz";
    EXPECT_GT(solved, 300) << printed[0];
    EXPECT_LE(solved, reference);
    for (std::size_t i = 2; i < c.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(c[i].c_str(), &end);
      EXPECT_TRUE(!c[i].empty() && *end == '\0' && std::isfinite(v)) << "cell " << i << " of " << printed[0];
    }
    if (s == "gssrtk spp") {
      EXPECT_EQ(c[2], "0.0") << "single point solutions are never fixed";
    }
    if (s == "gssrtk fbkf") {
      EXPECT_GT(std::stod(c[2]), 20.0) << "the filter fixes part of the drive";
    }
  }
  EXPECT_FALSE(containsNan(r.output)) << r.output;
  EXPECT_FALSE(containsNan(summary));
  EXPECT_EQ(r.output.find("Coming:"), std::string::npos) << "every solve mode runs in the demo";
}

TEST(Demo, SameSeedSameTableAndOptions) {
  const std::string a = workDir("seed-a"), b = workDir("seed-b"), c = workDir("seed-c");
  const Result ra = run("demo --no-rnx2rtkp --duration 120 --out-dir " + a);
  const Result rb = run("demo --no-rnx2rtkp --duration 120 --seed 1 --out-dir " + b);
  const Result rc = run("demo --no-rnx2rtkp --duration 120 --seed 5 --scenario " + gss::test::sourceDir() +
                        "/config/scenarios/severe.ini --out-dir " + c);
  ASSERT_EQ(ra.exitCode, 0) << ra.output;
  ASSERT_EQ(rb.exitCode, 0) << rb.output;
  ASSERT_EQ(rc.exitCode, 0) << rc.output;
  EXPECT_TRUE(rowsOf(ra.output, "rnx2rtkp -c").empty());
  EXPECT_EQ(readAll(a + "/truth.csv"), readAll(b + "/truth.csv"));
  EXPECT_NE(readAll(a + "/truth.csv"), readAll(c + "/truth.csv"));
  EXPECT_NE(rc.output.find("Scenario severe"), std::string::npos);
  for (const std::string& m : kModes) {
    const auto x = rowsOf(ra.output, "gssrtk " + m), y = rowsOf(rb.output, "gssrtk " + m);
    ASSERT_EQ(x.size(), 1u);
    ASSERT_EQ(y.size(), 1u);
    auto cx = cells(x[0]), cy = cells(y[0]);
    cx.pop_back(), cy.pop_back();  // the run time differs
    EXPECT_EQ(cx, cy) << m;
    EXPECT_EQ(cells(x[0])[1].substr(cells(x[0])[1].find('/')), "/121");
  }
}

TEST(Demo, HelpAndUsageErrors) {
  const Result help = run("demo --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("--out-dir"), std::string::npos);
  EXPECT_NE(help.output.find("--seed"), std::string::npos);
  EXPECT_EQ(run("demo --bogus").exitCode, 2);
  EXPECT_EQ(run("demo --seed x --out-dir " + workDir("bad")).exitCode, 2);
  EXPECT_EQ(run("demo --scenario /nonexistent.ini --out-dir " + workDir("bad2")).exitCode, 3);
  EXPECT_NE(run("--help").output.find("demo"), std::string::npos);
}
