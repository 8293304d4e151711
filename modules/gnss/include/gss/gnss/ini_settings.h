#pragma once
/** @file ini_settings.h
 *  The one INI store of the project (solve settings, simulator scenarios): `[section]` headers,
 *  `key = value` lines, `#`/`;` comments (also after a value), keys addressed as "section.key" in
 *  lower case. Every value remembers where it came from (file and line, or none for a command-line
 *  override) and whether it was read, so that a bad value can be reported where it was written and
 *  unread keys (typos) can be listed. Typed access and the error kind for overrides belong to the
 *  owners (apps' IniConfig, sim's ScenarioConfig). */
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace gss::gnss {

class IniSettings {
 public:
  struct Entry {
    std::string value;
    std::string file;  ///< empty for an override
    std::size_t line = 0;
    mutable bool used = false;
  };

  /** Reads an INI file; throws InputError (file, line, problem) on an unreadable file or a
   *  malformed line. Later keys replace earlier ones. */
  void loadFile(const std::string& path);
  /** Sets "section.key" (lower-cased) to `value`, as read from `file`:`line` (empty: an override). */
  void put(const std::string& key, const std::string& value, const std::string& file = "", std::size_t line = 0);
  /** Splits "section.key=value" (key lower-cased, blanks trimmed); false when malformed. */
  static bool splitAssignment(const std::string& text, std::string& key, std::string& value);

  bool has(const std::string& key) const { return entries_.count(key) != 0; }
  /** Marks the entry read and returns it, or nullptr. */
  const Entry* find(const std::string& key) const;
  /** Keys never looked up by find(). */
  std::vector<std::string> unusedKeys() const;
  const std::map<std::string, Entry>& entries() const { return entries_; }
  /** "key = 'value': problem" for an error message about `key`. */
  std::string describe(const std::string& key, const std::string& problem) const;

 private:
  std::map<std::string, Entry> entries_;
};

}  // namespace gss::gnss
