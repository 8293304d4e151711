#include "gss/gnss/error.h"

namespace gss::gnss {

static std::string formatInputError(const std::string& file, std::size_t line, const std::string& problem) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + problem : file + ": " + problem;
}

InputError::InputError(std::string file, std::size_t line, const std::string& problem)
    : std::runtime_error(formatInputError(file, line, problem)), file_(std::move(file)), line_(line), problem_(problem) {}

void WarningCounter::add(const std::string& kind, const std::string& firstDetail) {
  auto [it, inserted] = kinds_.try_emplace(kind, 0, firstDetail);
  ++it->second.first;
}

std::size_t WarningCounter::total() const {
  std::size_t n = 0;
  for (const auto& [kind, v] : kinds_) n += v.first;
  return n;
}

std::string WarningCounter::summary() const {
  std::string s;
  for (const auto& [kind, v] : kinds_) s += kind + ": " + std::to_string(v.first) + " (first: " + v.second + ")\n";
  return s;
}

}  // namespace gss::gnss
