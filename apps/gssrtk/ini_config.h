#pragma once
/** @file ini_config.h
 *  A small INI store: `[section]` headers, `key = value` lines, `#`/`;` comments. Keys are
 *  addressed as "section.key" (lower case). `--set section.key=value` assignments override the file.
 *  Every value remembers where it came from, so a bad value can be reported as "file:line: problem"
 *  (exit 3) or as a usage error for --set (exit 2). */
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace gss::app {

class IniConfig {
 public:
  struct Entry {
    std::string value;
    std::string file;      ///< empty for a --set assignment
    std::size_t line = 0;
    bool used = false;
  };

  /** Reads an INI file; throws gnss::InputError on an unreadable file or a malformed line. */
  void loadFile(const std::string& path);
  /** Sets "section.key" to `value` as read from `file`:`line` (a translated RTKLIB .conf line). */
  void put(const std::string& key, const std::string& value, const std::string& file, std::size_t line) {
    entries_[key] = Entry{value, file, line, false};
  }
  /** Applies "section.key=value"; throws UsageError when malformed. */
  void set(const std::string& assignment);

  bool has(const std::string& key) const { return entries_.count(key) != 0; }
  /** Marks the entry used and returns it, or nullptr. */
  const Entry* find(const std::string& key);
  /** Keys never looked up by find() (typos, or options of modes not implemented yet). */
  std::vector<std::string> unusedKeys() const;
  const std::map<std::string, Entry>& entries() const { return entries_; }

  /** Throws the right error kind for a bad value of `key`. */
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

 private:
  std::map<std::string, Entry> entries_;
};

}  // namespace gss::app
