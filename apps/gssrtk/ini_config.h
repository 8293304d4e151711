#pragma once
/** @file ini_config.h
 *  The solve settings: the project's INI store (gnss::IniSettings: `[section]` headers,
 *  `key = value` lines, keys "section.key", each value with its file and line) plus `--set
 *  section.key=value` overrides from the command line, and the error kind of a bad value: a value
 *  from a file is reported as "file:line: problem" (exit 3), one from --set as a usage error (exit 2). */
#include <string>
#include <vector>

#include "gss/gnss/ini_settings.h"

namespace gss::app {

class IniConfig : public gnss::IniSettings {
 public:
  /** Applies "section.key=value" from --set; throws UsageError when malformed. */
  void set(const std::string& assignment);
  /** Unread keys worth a note to the user: those given with --set, and those of a file whose section
   *  no mode reads (a typo). Keys of the known sections (spp, rtk, gss) in a file are settings of
   *  other modes (config/default.ini holds them all) and are not reported. */
  std::vector<std::string> unusedKeysToReport() const;
  /** Throws the right error kind for a bad value of `key`. */
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
};

}  // namespace gss::app
