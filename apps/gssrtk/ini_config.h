#pragma once
/** @file ini_config.h
 *  The solve settings: the project's INI store (gnss::IniSettings: `[section]` headers,
 *  `key = value` lines, keys "section.key", each value with its file and line) plus `--set
 *  section.key=value` overrides from the command line, and the error kind of a bad value: a value
 *  from a file is reported as "file:line: problem" (exit 3), one from --set as a usage error (exit 2). */
#include <string>

#include "gss/gnss/ini_settings.h"

namespace gss::app {

class IniConfig : public gnss::IniSettings {
 public:
  /** Applies "section.key=value" from --set; throws UsageError when malformed. */
  void set(const std::string& assignment);
  /** Throws the right error kind for a bad value of `key`. */
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
};

}  // namespace gss::app
