#pragma once
/** @file json_writer.h
 *  A tiny streaming JSON writer for the CLI's machine-readable outputs (`eval --json`, the degrader's
 *  faults.json). Keys are written in call order, so the output is deterministic; numbers that are
 *  not finite become `null` (JSON has no NaN). Two-space indentation, one member per line. */
#include <cstddef>
#include <string>
#include <vector>

namespace gss::app {

class JsonWriter {
 public:
  /** Containers: a key is given inside an object, omitted inside an array. */
  JsonWriter& beginObject(const char* key = nullptr);
  JsonWriter& endObject();
  JsonWriter& beginArray(const char* key = nullptr);
  JsonWriter& endArray();
  /** Members (key) or array elements (key == nullptr). */
  JsonWriter& value(const char* key, const std::string& text);
  JsonWriter& value(const char* key, const char* text) { return value(key, std::string(text)); }
  JsonWriter& value(const char* key, double number, int decimals);
  JsonWriter& value(const char* key, long long integer);
  JsonWriter& value(const char* key, std::size_t count) { return value(key, static_cast<long long>(count)); }
  JsonWriter& value(const char* key, int integer) { return value(key, static_cast<long long>(integer)); }
  JsonWriter& value(const char* key, bool flag);
  /** A number given as text (e.g. copied from a CSV); it must be a finite decimal number, else `null`. */
  JsonWriter& numberText(const char* key, const std::string& text);

  /** The document; complete once every container is closed. Ends with a newline. */
  std::string str() const { return out_ + "\n"; }

  /** `text` as a JSON string literal, quotes included (control characters as \u00XX). */
  static std::string quote(const std::string& text);

 private:
  void member(const char* key);  // separator, indentation and key of the next member or element
  void open(const char* key, char bracket);
  void close(char bracket);

  std::string out_;
  std::vector<bool> hasMembers_;  // one entry per open container
};

}  // namespace gss::app
