// `gssrtk solve --mode gss` (the global factor graph) end to end, against our fbkf on the same files:
//  - a clean shared dataset (Nagoya 1 m static): every epoch fixed as fbkf, and the fixed epochs
//    within 2 mm (3-D) of fbkf's fixed epochs, no wrong fix against the surveyed truth;
//  - the simulated urban-canyon preset (seed 1) against its truth: a smaller 3-D RMS than fbkf's and
//    no more wrong fixes (> 10 cm) than fbkf;
//  - config/default.ini documents every [gss] key with its default: loading it changes nothing;
//  - gss-window is still answered as not implemented (exit 2).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "test_paths.h"

namespace fs = std::filesystem;

namespace {

struct Epoch {
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  int q = 0;
};
using Track = std::map<long long, Epoch>;  // key: week * 604800000 + tow in ms

std::string quote(const std::string& s) { return "'" + s + "'"; }

int run(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string workDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gss_gssmode_it_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

Track readPos(const std::string& path) {
  Track t;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream in(line);
    long long week = 0;
    double tow = 0;
    Epoch e;
    in >> week >> tow >> e.pos.x() >> e.pos.y() >> e.pos.z() >> e.q;
    if (in) t[week * 604800000LL + std::llround(tow * 1000.0)] = e;
  }
  return t;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/** The number after `"key":` following the first occurrence of `after` (a crude but sufficient
 *  reader of `gssrtk eval --json`). */
double jsonNumber(const std::string& json, const std::string& after, const std::string& key) {
  std::size_t p = after.empty() ? 0 : json.find("\"" + after + "\"");
  if (p == std::string::npos) return NAN;
  p = json.find("\"" + key + "\"", p);
  if (p == std::string::npos) return NAN;
  p = json.find(':', p);
  return std::strtod(json.c_str() + p + 1, nullptr);
}

struct Eval {
  double fixPct = NAN, wrong = NAN, rms3d_m = NAN;
};
Eval evaluate(const std::string& sol, const std::string& truth, const std::string& dir, const std::string& tag) {
  const std::string out = dir + "/" + tag + ".json";
  const int status = std::system((quote(gss::test::gssrtkExe()) + " eval --json --sol " + quote(sol) + " --truth " +
                                   quote(truth) + " > " + quote(out) + " 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string j = slurp(out);
  Eval e;
  e.fixPct = jsonNumber(j, "", "fix_rate_pct");
  e.wrong = jsonNumber(j, "", "wrong_fixes");
  const std::size_t all = j.find("\"all\"");
  e.rms3d_m = all == std::string::npos ? NAN : jsonNumber(j.substr(all), "spatial", "rms_m");
  return e;
}

std::string baseXyz(const std::string& file) {
  std::ifstream f(file);
  double x = 0, y = 0, z = 0;
  f >> x >> y >> z;
  std::ostringstream s;
  s.precision(12);
  s << x << "," << y << "," << z;
  return s.str();
}

}  // namespace

TEST(GssMode, CleanStaticDatasetMatchesFbkfFixes) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(base, "static-1m-nagoya-2024/base.obs");
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  GSS_REQUIRE_DATASET(bxyz, "static-1m-nagoya-2024/base.xyz");
  GSS_REQUIRE_DATASET(truth, "static-1m-nagoya-2024/truth.xyz");
  const std::string dir = workDir("nagoya");
  const std::string common = quote(gss::test::gssrtkExe()) + " solve --rover " + quote(rover) + " --base " + quote(base) +
                             " --nav " + quote(nav) + " --base-pos " + baseXyz(bxyz) +
                             " --systems G,E,J --elmask 15 --ratio 3 --freqs 2";
  ASSERT_EQ(run(common + " --mode fbkf --out " + quote(dir + "/fbkf.pos")), 0);
  ASSERT_EQ(run(common + " --mode gss --out " + quote(dir + "/gss.pos")), 0);
  const Track f = readPos(dir + "/fbkf.pos"), g = readPos(dir + "/gss.pos");
  ASSERT_GT(g.size(), 250u);
  EXPECT_EQ(g.size(), f.size());
  std::size_t both = 0, gFixed = 0, fFixed = 0;
  double sum2 = 0, worst = 0;
  for (const auto& [t, e] : g) {
    gFixed += e.q == 1;
    const auto it = f.find(t);
    if (it == f.end()) continue;
    fFixed += it->second.q == 1;
    if (e.q != 1 || it->second.q != 1) continue;
    const double d = (e.pos - it->second.pos).norm();
    sum2 += d * d;
    worst = std::max(worst, d);
    ++both;
  }
  EXPECT_GE(gFixed, fFixed);
  ASSERT_GT(both, 250u);
  EXPECT_LT(std::sqrt(sum2 / double(both)), 0.002) << "gss vs fbkf fixed epochs, 3-D RMS difference";
  EXPECT_LT(worst, 0.005);
  const Eval ev = evaluate(dir + "/gss.pos", truth, dir, "gss");
  EXPECT_EQ(ev.wrong, 0.0);
  EXPECT_LT(ev.rms3d_m, 0.01);

  // Loading config/default.ini (every [gss] key at its default) changes nothing.
  ASSERT_EQ(run(common + " --mode gss --config " + quote(gss::test::sourceDir() + "/config/default.ini") + " --out " +
                quote(dir + "/gss_ini.pos")),
            0);
  EXPECT_EQ(slurp(dir + "/gss_ini.pos"), slurp(dir + "/gss.pos"));
  // An unknown [gss] key is a usage error; gss-window is not implemented yet.
  EXPECT_EQ(run(common + " --mode gss --set gss.no_such_key=1 --out " + quote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss-window --out " + quote(dir + "/x.pos")), 2);
}

TEST(GssMode, SimulatedUrbanCanyonBeatsFbkf) {
  const std::string dir = workDir("urban");
  const std::string exe = quote(gss::test::gssrtkExe());
  ASSERT_EQ(run(exe + " simulate --scenario " + quote(gss::test::sourceDir() + "/config/scenarios/urban-canyon.ini") +
                " --seed 1 --quiet --out-dir " + quote(dir)),
            0);
  const std::string common = exe + " solve --rover " + quote(dir + "/rover.obs") + " --base " + quote(dir + "/base.obs") +
                             " --nav " + quote(dir + "/nav.rnx") + " --base-pos " + baseXyz(dir + "/base.xyz") +
                             " --systems G,E --elmask 15 --ratio 3 --freqs 2 --armode continuous";
  ASSERT_EQ(run(common + " --mode fbkf --out " + quote(dir + "/fbkf.pos")), 0);
  ASSERT_EQ(run(common + " --mode gss --out " + quote(dir + "/gss.pos")), 0);
  const Eval f = evaluate(dir + "/fbkf.pos", dir + "/truth.csv", dir, "fbkf");
  const Eval g = evaluate(dir + "/gss.pos", dir + "/truth.csv", dir, "gss");
  std::printf("urban canyon seed 1: fbkf fix %.1f %% wrong %.0f 3-D RMS %.3f m; gss fix %.1f %% wrong %.0f 3-D RMS %.3f m\n",
              f.fixPct, f.wrong, f.rms3d_m, g.fixPct, g.wrong, g.rms3d_m);
  EXPECT_LT(g.rms3d_m, 0.8 * f.rms3d_m);
  EXPECT_LE(g.wrong, f.wrong);
  EXPECT_GT(g.fixPct, 0.8 * f.fixPct);
}
