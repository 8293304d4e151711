#pragma once
// Helpers for writing small RINEX observation snippets in tests (fixed columns made readable).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "gss/gnss/line_reader.h"

namespace gss::test {

/** A header line: content padded to 60 columns, then the label padded to 20 (81 bytes with '\n'). */
inline std::string hdr(const std::string& content, const std::string& label) {
  std::string s = content.substr(0, 60);
  s.resize(60, ' ');
  s += label;
  s.resize(80, ' ');
  return s + "\n";
}

/** One observation field: value right-aligned in 14 columns, then LLI and SSI. */
inline std::string fld(const std::string& value, char lli = ' ', char ssi = ' ') {
  std::string s = value.size() < 14 ? std::string(14 - value.size(), ' ') + value : value;
  return s + lli + ssi;
}
inline std::string blankFld() { return std::string(16, ' '); }

/** A file in the temporary directory, removed at scope exit. */
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_((std::filesystem::temp_directory_path() / ("gss_obs_" + std::to_string(::getpid()) + "_" + name)).string()) {
    std::ofstream(path_, std::ios::binary) << text;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/** Lines from a string (for fast mutation loops without files). */
class StringLineReader final : public gnss::LineReader {
 public:
  StringLineReader(std::string text, std::string name) : text_(std::move(text)), name_(std::move(name)) {}
  bool getLine(std::string& line) override {
    if (pos_ >= text_.size()) return false;
    std::size_t nl = text_.find('\n', pos_);
    if (nl == std::string::npos) nl = text_.size();
    line.assign(text_, pos_, nl - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = nl + 1;
    ++line_;
    return true;
  }
  std::size_t lineNumber() const override { return line_; }
  const std::string& fileName() const override { return name_; }

 private:
  std::string text_, name_;
  std::size_t pos_ = 0, line_ = 0;
};

}  // namespace gss::test
