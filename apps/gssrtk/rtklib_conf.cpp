#include "rtklib_conf.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/line_reader.h"
#include "gss/gnss/satellite.h"

namespace gss::app {

namespace {

struct ConfLine {
  std::string key, value;
  std::size_t line = 0;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

/** One RTKLIB options file, read whole so that the translation can look at posmode first. */
class ConfFile {
 public:
  explicit ConfFile(const std::string& path) : path_(path) {
    gnss::FileLineReader in(path);
    std::string raw;
    while (in.getLine(raw)) {
      std::string t = trim(raw);
      if (t.empty() || t[0] == '#') continue;
      if (const auto c = t.find('#'); c != std::string::npos) t = trim(t.substr(0, c));
      const auto eq = t.find('=');
      if (eq == std::string::npos || trim(t.substr(0, eq)).empty())
        throw gnss::InputError(path, in.lineNumber(), "expected 'key =value' (RTKLIB options file): '" + t + "'");
      ConfLine l{trim(t.substr(0, eq)), trim(t.substr(eq + 1)), in.lineNumber()};
      lines_[l.key] = l;
    }
  }
  const ConfLine* find(const std::string& key) const {
    const auto it = lines_.find(key);
    return it == lines_.end() ? nullptr : &it->second;
  }
  const std::map<std::string, ConfLine>& lines() const { return lines_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const ConfLine& l, const std::string& problem) const {
    throw gnss::InputError(path_, l.line, l.key + " = '" + l.value + "': " + problem);
  }
  /** Index of the value in RTKLIB's enumeration `names` (by name or by number). */
  int enumIndex(const ConfLine& l, const std::vector<std::string>& names) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (l.value == names[i] || l.value == std::to_string(i)) return int(i);
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i) list += (i ? "," : "") + std::to_string(i) + ":" + names[i];
    fail(l, "expected one of (" + list + ")");
  }
  double number(const ConfLine& l) const {
    char* end = nullptr;
    const double v = std::strtod(l.value.c_str(), &end);
    if (l.value.empty() || *end != '\0' || !std::isfinite(v)) fail(l, "expected a number");
    return v;
  }

 private:
  std::string path_;
  std::map<std::string, ConfLine> lines_;
};

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

/** pos1-navsys bit mask (1 GPS, 2 SBAS, 4 GLONASS, 8 Galileo, 16 QZSS, 32 BeiDou, 64 NavIC) -> letters. */
std::string systemLetters(const ConfFile& f, const ConfLine& l, RtklibConfImport& out) {
  const double v = f.number(l);
  if (v < 1 || v > 127 || v != std::floor(v)) f.fail(l, "expected a system bit mask 1..127");
  const int m = int(v);
  std::string s;
  const std::pair<int, const char*> bits[] = {{1, "G"}, {4, "R"}, {8, "E"}, {16, "J"}, {32, "C"}};
  for (const auto& [bit, letter] : bits)
    if (m & bit) s += (s.empty() ? "" : ",") + std::string(letter);
  if (m & 2) out.ignored.push_back(l.key + "=" + l.value + " (line " + std::to_string(l.line) + "): SBAS not supported");
  if (m & 64) out.ignored.push_back(l.key + "=" + l.value + " (line " + std::to_string(l.line) + "): NavIC not supported");
  if (s.empty()) f.fail(l, "none of the systems gssrtk processes (GPS, GLONASS, Galileo, QZSS, BeiDou)");
  return s;
}

/** pos1-exclsats: "G01 R05"; RTKLIB's "+G01" (include a satellite that is unhealthy) is ignored. */
std::string excludedList(const ConfFile& f, const ConfLine& l, RtklibConfImport& out) {
  std::string list, token;
  std::istringstream in(l.value);
  while (in >> token) {
    if (token[0] == '+') {
      out.ignored.push_back(l.key + " " + token + " (line " + std::to_string(l.line) + "): forced inclusion not supported");
      continue;
    }
    gnss::SatelliteSet one;
    if (!one.parse(token)) f.fail(l, "'" + token + "' is not a satellite id like G01");
    list += (list.empty() ? "" : " ") + token;
  }
  return list;
}

}  // namespace

bool isRtklibConfName(const std::string& path) {
  return path.size() > 5 && path.compare(path.size() - 5, 5, ".conf") == 0;
}

RtklibConfImport importRtklibConf(const std::string& path, IniConfig& cfg) {
  const ConfFile f(path);
  RtklibConfImport out;
  std::map<std::string, bool> handled;
  auto line = [&](const char* key) {
    const ConfLine* l = f.find(key);
    if (l) handled[key] = true;
    return l;
  };

  // Mode: pos1-posmode (single / kinematic / static) and pos1-soltype (forward / backward / combined).
  bool spp = false;
  if (const ConfLine* l = line("pos1-posmode")) {
    const int m = f.enumIndex(*l, {"single", "dgps", "kinematic", "static", "movingbase", "fixed", "ppp-kine",
                                   "ppp-static", "ppp-fixed"});
    if (m != 0 && m != 2 && m != 3) f.fail(*l, "gssrtk processes single, kinematic and static only");
    spp = m == 0;
    if (!spp) cfg.put("rtk.model", m == 3 ? "static" : "kinematic", path, l->line);
    if (spp) out.mode = "spp";
  }
  const std::string sec = spp ? "spp." : "rtk.";
  if (const ConfLine* l = line("pos1-soltype")) {
    const int s = f.enumIndex(*l, {"forward", "backward", "combined"});
    if (!spp) out.mode = s == 0 ? "forward" : s == 1 ? "backward" : "fbkf";
  } else if (!spp && f.find("pos1-posmode")) {
    out.mode = "forward";  // RTKLIB's default solution type
  }
  if (const ConfLine* l = line("pos1-frequency")) {
    const int n = f.enumIndex(*l, {"", "l1", "l1+l2", "l1+l2+l5", "l1+l2+l5+l6", "l1+l2+l5+l6+l7"});
    if (n == 0) f.fail(*l, "expected a frequency set");
    if (n > 3) out.ignored.push_back(l->key + "=" + l->value + " (line " + std::to_string(l->line) + "): only L1+L2+L5 used");
    if (!spp) cfg.put("rtk.freqs", std::to_string(std::min(n, 3)), path, l->line);
  }
  if (const ConfLine* l = line("pos1-elmask")) {
    const double d = f.number(*l);
    if (d < 0 || d >= 90) f.fail(*l, "expected an elevation mask in [0, 90) degrees");
    cfg.put(sec + "elmask", fmt(d), path, l->line);
  }
  if (const ConfLine* l = line("pos1-navsys")) cfg.put(sec + "systems", systemLetters(f, *l, out), path, l->line);
  if (const ConfLine* l = line("pos1-exclsats")) cfg.put(sec + "exclude", excludedList(f, *l, out), path, l->line);
  if (const ConfLine* l = line("pos1-ionoopt")) {
    const int i = f.enumIndex(*l, {"off", "brdc", "sbas", "dual-freq", "est-stec", "ionex-tec", "qzs-brdc"});
    if (i > 1) out.ignored.push_back(l->key + "=" + l->value + " (line " + std::to_string(l->line) + "): only off/brdc");
    else cfg.put(sec + "iono", i == 1 ? "on" : "off", path, l->line);
  }
  if (const ConfLine* l = line("pos1-tropopt")) {
    const int i = f.enumIndex(*l, {"off", "saas", "sbas", "est-ztd", "est-ztdgrad"});
    if (i > 1) out.ignored.push_back(l->key + "=" + l->value + " (line " + std::to_string(l->line) + "): only off/saas");
    else cfg.put(sec + "trop", i == 1 ? "on" : "off", path, l->line);
  }

  // RTK filter and ambiguity resolution.
  if (!spp) {
    if (const ConfLine* l = line("pos1-dynamics")) cfg.put("rtk.dynamics", f.enumIndex(*l, {"off", "on"}) ? "on" : "off", path, l->line);
    if (const ConfLine* l = line("pos2-armode")) {
      const int a = f.enumIndex(*l, {"off", "continuous", "instantaneous", "fix-and-hold"});
      cfg.put("rtk.armode", a == 0 ? "off" : a == 1 ? "continuous" : a == 2 ? "instantaneous" : "fix-and-hold", path, l->line);
    }
    const std::pair<const char*, const char*> numbers[] = {
        {"pos2-arthres", "rtk.ratio"},        {"pos2-arminfix", "rtk.min_fix_hold"}, {"pos2-elmaskar", "rtk.ar_elmask"},
        {"pos2-arlockcnt", "rtk.min_lock"},   {"pos2-maxage", "rtk.max_age"},       {"pos2-rejionno", "rtk.gate_phase"},
        {"pos2-slipthres", "rtk.slip_gf"},    {"stats-eratio1", "rtk.eratio"},      {"stats-errphase", "rtk.err_a"},
        {"stats-errphaseel", "rtk.err_b"},    {"stats-prnaccelh", "rtk.accel_h"},   {"stats-prnaccelv", "rtk.accel_v"},
        {"stats-prnbias", "rtk.bias_noise"},
    };
    for (const auto& [key, ours] : numbers)
      if (const ConfLine* l = line(key)) cfg.put(ours, fmt(f.number(*l)), path, l->line);
  }

  // Base position: ant2-postype llh (deg, deg, m) or xyz (ECEF m); rinexhead = the header (our default).
  if (const ConfLine* l = line("ant2-postype")) {
    const int t = f.enumIndex(*l, {"llh", "xyz", "single", "posfile", "rinexhead", "rtcm", "raw"});
    const ConfLine* p[3] = {line("ant2-pos1"), line("ant2-pos2"), line("ant2-pos3")};
    if (t <= 1 && !spp) {
      for (const ConfLine* c : p)
        if (!c) f.fail(*l, "needs ant2-pos1, ant2-pos2 and ant2-pos3");
      const Eigen::Vector3d v(f.number(*p[0]), f.number(*p[1]), f.number(*p[2]));
      if (t == 0) {
        if (std::fabs(v[0]) > 90 || std::fabs(v[1]) > 360) f.fail(*p[0], "expected latitude/longitude in degrees");
        out.basePosition_m = gnss::geodeticToEcef({v[0] * gnss::kDegToRad, v[1] * gnss::kDegToRad, v[2]});
      } else {
        if (v.norm() < 6.0e6 || v.norm() > 7.0e6) f.fail(*p[0], "not an ECEF position near the Earth's surface");
        out.basePosition_m = v;
      }
    } else if (t != 4 && !spp) {
      out.ignored.push_back(l->key + "=" + l->value + " (line " + std::to_string(l->line) +
                            "): base position taken from the RINEX header (or give --base-pos)");
    }
  }
  if (const ConfLine* l = line("out-solformat")) {
    const int s = f.enumIndex(*l, {"llh", "xyz", "enu", "nmea"});
    out.solutionFormat = s == 0 ? "llh" : s == 1 ? "xyz" : s == 2 ? "enu" : "nmea";
  }

  for (const auto& [key, l] : f.lines())
    if (!handled.count(key)) out.ignored.push_back(key + "=" + l.value + " (line " + std::to_string(l.line) + ")");
  return out;
}

}  // namespace gss::app
