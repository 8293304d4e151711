#pragma once
/** @file scenario_config.h
 *  Key/value settings of a simulation scenario: a tiny INI reader (`[section]`, `key = value`,
 *  `#`/`;` comments) plus `section.key=value` overrides. Keys are "section.key", lower case. Every
 *  value remembers its file and line so that a bad value is reported as InputError(file, line,
 *  problem). The sim module keeps its own reader so that it does not depend on the apps. */
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gss::sim {

class ScenarioConfig {
 public:
  struct Entry {
    std::string value;
    std::string file;  ///< empty for an override
    std::size_t line = 0;
    mutable bool used = false;
  };

  /** Reads an INI file; throws gnss::InputError for an unreadable file or a malformed line. */
  void loadFile(const std::string& path);
  /** "section.key=value"; throws gnss::InputError (file "<override>") when malformed. */
  void set(const std::string& assignment);
  void set(const std::string& key, const std::string& value);

  bool has(const std::string& key) const { return entries_.count(key) != 0; }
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

  /** Keys never read (typos). */
  std::vector<std::string> unusedKeys() const;
  const std::map<std::string, Entry>& entries() const { return entries_; }
  /** Throws InputError naming where `key` came from. */
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

 private:
  const Entry* find(const std::string& key) const;
  std::map<std::string, Entry> entries_;
};

}  // namespace gss::sim
