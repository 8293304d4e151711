#include "gss/sim/scenario_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "gss/gnss/error.h"

namespace gss::sim {

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}
bool parseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}
}  // namespace

void ScenarioConfig::set(const std::string& assignment) {
  std::string key, value;
  if (!splitAssignment(assignment, key, value))
    throw gnss::InputError("<override>", 0, "expected section.key=value: '" + assignment + "'");
  put(key, value);
}

std::string ScenarioConfig::text(const std::string& key, const std::string& fallback) const {
  const Entry* e = find(key);
  return e ? e->value : fallback;
}

double ScenarioConfig::number(const std::string& key, double fallback) const {
  const Entry* e = find(key);
  if (!e) return fallback;
  double v = 0;
  if (!parseDouble(e->value, v)) fail(key, "not a finite number");
  return v;
}

double ScenarioConfig::number(const std::string& key, double fallback, double lo, double hi) const {
  const double v = number(key, fallback);
  if (v < lo || v > hi) fail(key, "outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

int ScenarioConfig::integer(const std::string& key, int fallback, int lo, int hi) const {
  const double v = number(key, fallback, lo, hi);
  if (v != std::floor(v)) fail(key, "not an integer");
  return int(v);
}

bool ScenarioConfig::flag(const std::string& key, bool fallback) const {
  const Entry* e = find(key);
  if (!e) return fallback;
  const std::string v = lower(e->value);
  if (v == "true" || v == "yes" || v == "on" || v == "1") return true;
  if (v == "false" || v == "no" || v == "off" || v == "0") return false;
  fail(key, "expected true or false");
}

std::vector<std::string> ScenarioConfig::list(const std::string& key) const {
  std::vector<std::string> out;
  const Entry* e = find(key);
  if (!e) return out;
  std::size_t b = 0;
  while (b <= e->value.size()) {
    std::size_t c = e->value.find(',', b);
    if (c == std::string::npos) c = e->value.size();
    const std::string item = trim(e->value.substr(b, c - b));
    if (!item.empty()) out.push_back(item);
    b = c + 1;
  }
  return out;
}

Eigen::Vector3d ScenarioConfig::triple(const std::string& key, const Eigen::Vector3d& fallback) const {
  if (!has(key)) return fallback;
  const std::vector<std::string> items = list(key);
  Eigen::Vector3d v;
  if (items.size() != 3) fail(key, "expected three comma-separated numbers");
  for (int i = 0; i < 3; ++i)
    if (!parseDouble(items[std::size_t(i)], v[i])) fail(key, "expected three comma-separated numbers");
  return v;
}

void ScenarioConfig::fail(const std::string& key, const std::string& problem) const {
  const auto it = entries().find(key);
  if (it != entries().end() && !it->second.file.empty())
    throw gnss::InputError(it->second.file, it->second.line, describe(key, problem));
  throw gnss::InputError("<override>", 0, describe(key, problem));
}

}  // namespace gss::sim
