#pragma once
/** @file scenario_config.h
 *  Key/value settings of a simulation scenario: the project's INI store (gnss::IniSettings) with
 *  typed accessors and `section.key=value` overrides. A bad value is reported as InputError(file,
 *  line, problem), or with file "<override>" when it came from set(). */
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/ini_settings.h"

namespace gss::sim {

class ScenarioConfig : public gnss::IniSettings {
 public:
  /** "section.key=value"; throws gnss::InputError (file "<override>") when malformed. */
  void set(const std::string& assignment);
  void set(const std::string& key, const std::string& value) { put(key, value); }

  std::string text(const std::string& key, const std::string& fallback) const;
  double number(const std::string& key, double fallback) const;
  /** number() that must lie in [lo, hi]. */
  double number(const std::string& key, double fallback, double lo, double hi) const;
  int integer(const std::string& key, int fallback, int lo, int hi) const;
  bool flag(const std::string& key, bool fallback) const;  ///< true/false/yes/no/on/off/1/0
  /** Comma-separated list (blanks trimmed, empty items dropped). */
  std::vector<std::string> list(const std::string& key) const;
  /** "a,b,c" as three numbers; `fallback` when absent. */
  Eigen::Vector3d triple(const std::string& key, const Eigen::Vector3d& fallback) const;

  /** Throws InputError naming where `key` came from ("<override>" for set()). */
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
};

}  // namespace gss::sim
