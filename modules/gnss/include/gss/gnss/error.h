#pragma once
/** @file error.h
 *  Input errors that name the file, the line and the problem, and a warning counter for
 *  problems that can be skipped safely. */
#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>

namespace gss::gnss {

/** Thrown for unreadable or invalid input. `what()` reads "file:line: problem". The CLI maps it to
 *  exit code 3. line == 0 means "not tied to a line" (e.g. cannot open). */
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::size_t line, const std::string& problem);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string problem_;
};

/** Counts skipped-but-safe problems by kind, keeping the first occurrence for the message. */
class WarningCounter {
 public:
  void add(const std::string& kind, const std::string& firstDetail);
  std::size_t total() const;
  /** One line per kind: "kind: N (first: detail)". Empty when nothing was counted. */
  std::string summary() const;
  const std::map<std::string, std::pair<std::size_t, std::string>>& kinds() const { return kinds_; }

 private:
  std::map<std::string, std::pair<std::size_t, std::string>> kinds_;
};

}  // namespace gss::gnss
