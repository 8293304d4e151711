#include "gss/gnss/ini_settings.h"

#include <algorithm>
#include <cctype>

#include "gss/gnss/error.h"
#include "gss/gnss/line_reader.h"

namespace gss::gnss {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}
bool validName(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; });
}

}  // namespace

void IniSettings::loadFile(const std::string& path) {
  FileLineReader in(path);
  std::string line, section;
  while (in.getLine(line)) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';') continue;
    if (t.front() == '[') {
      if (t.back() != ']' || !validName(trim(t.substr(1, t.size() - 2))))
        throw InputError(path, in.lineNumber(), "malformed section header '" + t + "'");
      section = lower(trim(t.substr(1, t.size() - 2)));
      continue;
    }
    const std::size_t eq = t.find('=');
    if (eq == std::string::npos) throw InputError(path, in.lineNumber(), "expected 'key = value': '" + t + "'");
    const std::string key = lower(trim(t.substr(0, eq)));
    if (!validName(key)) throw InputError(path, in.lineNumber(), "invalid key '" + key + "'");
    if (section.empty()) throw InputError(path, in.lineNumber(), "key '" + key + "' outside a [section]");
    std::string value = trim(t.substr(eq + 1));
    if (const std::size_t c = value.find_first_of("#;"); c != std::string::npos) value = trim(value.substr(0, c));
    put(section + "." + key, value, path, in.lineNumber());
  }
}

void IniSettings::put(const std::string& key, const std::string& value, const std::string& file, std::size_t line) {
  entries_[lower(key)] = Entry{value, file, line, false};
}

bool IniSettings::splitAssignment(const std::string& text, std::string& key, std::string& value) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) return false;
  key = lower(trim(text.substr(0, eq)));
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos || !validName(key.substr(0, dot)) || !validName(key.substr(dot + 1))) return false;
  value = trim(text.substr(eq + 1));
  return true;
}

const IniSettings::Entry* IniSettings::find(const std::string& key) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) return nullptr;
  it->second.used = true;
  return &it->second;
}

std::vector<std::string> IniSettings::unusedKeys() const {
  std::vector<std::string> keys;
  for (const auto& [k, e] : entries_)
    if (!e.used) keys.push_back(k);
  return keys;
}

std::string IniSettings::describe(const std::string& key, const std::string& problem) const {
  const auto it = entries_.find(key);
  return key + " = '" + (it == entries_.end() ? "" : it->second.value) + "': " + problem;
}

}  // namespace gss::gnss
