#include "ini_config.h"

#include <algorithm>
#include <cctype>

#include "cli_args.h"
#include "gss/gnss/error.h"
#include "gss/gnss/line_reader.h"

namespace gss::app {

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
bool validName(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}
}  // namespace

void IniConfig::loadFile(const std::string& path) {
  gnss::FileLineReader in(path);
  std::string line, section;
  while (in.getLine(line)) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';') continue;
    if (t.front() == '[') {
      if (t.back() != ']' || !validName(trim(t.substr(1, t.size() - 2))))
        throw gnss::InputError(path, in.lineNumber(), "malformed section header '" + t + "'");
      section = lower(trim(t.substr(1, t.size() - 2)));
      continue;
    }
    const std::size_t eq = t.find('=');
    if (eq == std::string::npos) throw gnss::InputError(path, in.lineNumber(), "expected 'key = value': '" + t + "'");
    const std::string key = lower(trim(t.substr(0, eq)));
    if (!validName(key)) throw gnss::InputError(path, in.lineNumber(), "invalid key '" + key + "'");
    if (section.empty()) throw gnss::InputError(path, in.lineNumber(), "key '" + key + "' outside a [section]");
    std::string value = trim(t.substr(eq + 1));
    if (const std::size_t c = value.find_first_of("#;"); c != std::string::npos) value = trim(value.substr(0, c));
    entries_[section + "." + key] = Entry{value, path, in.lineNumber(), false};
  }
}

void IniConfig::set(const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  const std::string key = eq == std::string::npos ? "" : lower(trim(assignment.substr(0, eq)));
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos || !validName(key.substr(0, dot)) || !validName(key.substr(dot + 1)))
    throw UsageError("--set: expected section.key=value: '" + assignment + "'");
  entries_[key] = Entry{trim(assignment.substr(eq + 1)), "", 0, false};
}

const IniConfig::Entry* IniConfig::find(const std::string& key) {
  const auto it = entries_.find(key);
  if (it == entries_.end()) return nullptr;
  it->second.used = true;
  return &it->second;
}

std::vector<std::string> IniConfig::unusedKeys() const {
  std::vector<std::string> keys;
  for (const auto& [k, e] : entries_)
    if (!e.used) keys.push_back(k);
  return keys;
}

void IniConfig::fail(const std::string& key, const std::string& problem) const {
  const auto it = entries_.find(key);
  const std::string msg = key + " = '" + (it == entries_.end() ? "" : it->second.value) + "': " + problem;
  if (it != entries_.end() && !it->second.file.empty()) throw gnss::InputError(it->second.file, it->second.line, msg);
  throw UsageError("--set " + msg);
}

}  // namespace gss::app
