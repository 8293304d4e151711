// Tiny JSON writer (see json_writer.h): no dependency, deterministic member order.
#include "json_writer.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace gss::app {

std::string JsonWriter::quote(const std::string& text) {
  std::string q = "\"";
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"') q += "\\\"";
    else if (c == '\\') q += "\\\\";
    else if (c == '\n') q += "\\n";
    else if (c == '\t') q += "\\t";
    else if (c == '\r') q += "\\r";
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      q += buf;
    } else q += ch;  // UTF-8 bytes pass through unchanged
  }
  return q + "\"";
}

void JsonWriter::member(const char* key) {
  if (hasMembers_.empty()) {
    if (!out_.empty()) throw std::logic_error("JsonWriter: a second top-level value");
    if (key) throw std::logic_error("JsonWriter: a key outside an object");
    return;
  }
  if (hasMembers_.back()) out_ += ',';
  hasMembers_.back() = true;
  out_ += '\n';
  out_.append(2 * hasMembers_.size(), ' ');
  if (key) out_ += quote(key) + ": ";
}

void JsonWriter::open(const char* key, char bracket) {
  member(key);
  out_ += bracket;
  hasMembers_.push_back(false);
}

void JsonWriter::close(char bracket) {
  if (hasMembers_.empty()) throw std::logic_error("JsonWriter: closing a container that is not open");
  const bool any = hasMembers_.back();
  hasMembers_.pop_back();
  if (any) {
    out_ += '\n';
    out_.append(2 * hasMembers_.size(), ' ');
  }
  out_ += bracket;
}

JsonWriter& JsonWriter::beginObject(const char* key) { open(key, '{'); return *this; }
JsonWriter& JsonWriter::endObject() { close('}'); return *this; }
JsonWriter& JsonWriter::beginArray(const char* key) { open(key, '['); return *this; }
JsonWriter& JsonWriter::endArray() { close(']'); return *this; }

JsonWriter& JsonWriter::value(const char* key, const std::string& text) {
  member(key);
  out_ += quote(text);
  return *this;
}

JsonWriter& JsonWriter::value(const char* key, double number, int decimals) {
  member(key);
  if (!std::isfinite(number)) {
    out_ += "null";
    return *this;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, number);
  std::string s = buf;
  if (s == "-0" || s.find_first_not_of("-0.") == std::string::npos) s = s.substr(s[0] == '-' ? 1 : 0);  // no "-0.000"
  out_ += s;
  return *this;
}

JsonWriter& JsonWriter::value(const char* key, long long integer) {
  member(key);
  out_ += std::to_string(integer);
  return *this;
}

JsonWriter& JsonWriter::value(const char* key, bool flag) {
  member(key);
  out_ += flag ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::numberText(const char* key, const std::string& text) {
  // JSON number grammar: -?(0|[1-9]\d*)(\.\d+)?([eE][+-]?\d+)?
  std::size_t i = 0;
  const auto digits = [&]() {
    const std::size_t b = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
    return i - b;
  };
  bool ok = true;
  if (i < text.size() && text[i] == '-') ++i;
  const std::size_t intStart = i;
  const std::size_t nInt = digits();
  ok = nInt > 0 && !(nInt > 1 && text[intStart] == '0');
  if (ok && i < text.size() && text[i] == '.') ++i, ok = digits() > 0;
  if (ok && i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    ok = digits() > 0;
  }
  ok = ok && i == text.size();
  member(key);
  out_ += ok ? text : "null";
  return *this;
}

}  // namespace gss::app
