#pragma once
/** @file settings_table.h
 *  One INI section read into an options struct: a table "key -> setter" with the value parsers every
 *  section needs (a number in a range, on/off), and the read loop (unknown keys of the section are
 *  errors at their file:line, bad values too). Used by the [spp], [rtk] and [gss] sections. */
#include <cstdio>
#include <cmath>
#include <functional>
#include <map>
#include <string>

#include "cli_args.h"
#include "ini_config.h"

namespace gss::app {

template <class Options>
struct SettingsTable {
  /** Applies `value` to the options, or sets `problem`. */
  using Setter = std::function<void(Options&, const std::string& value, std::string& problem)>;
  using Table = std::map<std::string, Setter>;

  /** A number in [lo, hi]. */
  static Setter number(double lo, double hi, std::function<void(Options&, double)> apply) {
    return [=](Options& o, const std::string& v, std::string& problem) {
      try {
        const double x = parseNumber(v, "");
        if (x < lo || x > hi) throw UsageError("");
        apply(o, x);
      } catch (const UsageError&) {
        char range[64];
        std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
        problem = std::string("expected a number in ") + range;
      }
    };
  }
  /** A whole number in [lo, hi]. */
  static Setter wholeNumber(double lo, double hi, std::function<void(Options&, double)> apply) {
    return [=](Options& o, const std::string& v, std::string& problem) {
      number(lo, hi, [&](Options& oo, double x) {
        if (x == std::floor(x)) apply(oo, x);
        else problem = "not whole";
      })(o, v, problem);
      if (problem.empty()) return;
      char range[64];
      std::snprintf(range, sizeof range, "[%g, %g]", lo, hi);
      problem = std::string("expected a whole number in ") + range;
    };
  }
  /** on/off (also 1/0, true/false, yes/no). */
  static Setter flag(std::function<void(Options&, bool)> apply) {
    return [=](Options& o, const std::string& v, std::string& problem) {
      if (v == "1" || v == "on" || v == "true" || v == "yes") apply(o, true);
      else if (v == "0" || v == "off" || v == "false" || v == "no") apply(o, false);
      else problem = "expected on/off";
    };
  }
  /** Reads section `section` of `cfg` into `o` (defaults where a key is absent). `where` names the
   *  documentation of the keys in the unknown-key error. */
  static void read(IniConfig& cfg, const std::string& section, const Table& table, Options& o, const char* where) {
    const std::string prefix = section + ".";
    for (const auto& [key, entry] : cfg.entries()) {
      if (key.rfind(prefix, 0) != 0) continue;
      if (table.find(key.substr(prefix.size())) == table.end())
        cfg.fail(key, "unknown [" + section + "] key (see " + where + ")");
    }
    for (const auto& [name, setter] : table) {
      const IniConfig::Entry* e = cfg.find(prefix + name);
      if (!e) continue;
      std::string problem;
      setter(o, e->value, problem);
      if (!problem.empty()) cfg.fail(prefix + name, problem);
    }
  }
};

}  // namespace gss::app
