#include "ini_config.h"

#include "cli_args.h"
#include "gss/gnss/error.h"

namespace gss::app {

void IniConfig::set(const std::string& assignment) {
  std::string key, value;
  if (!splitAssignment(assignment, key, value)) throw UsageError("--set: expected section.key=value: '" + assignment + "'");
  put(key, value);
}

void IniConfig::fail(const std::string& key, const std::string& problem) const {
  const auto it = entries().find(key);
  if (it != entries().end() && !it->second.file.empty())
    throw gnss::InputError(it->second.file, it->second.line, describe(key, problem));
  throw UsageError("--set " + describe(key, problem));
}

}  // namespace gss::app
