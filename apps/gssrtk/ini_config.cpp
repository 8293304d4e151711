#include "ini_config.h"

#include "cli_args.h"
#include "gss/gnss/error.h"

namespace gss::app {

void IniConfig::set(const std::string& assignment) {
  std::string key, value;
  if (!splitAssignment(assignment, key, value)) throw UsageError("--set: expected section.key=value: '" + assignment + "'");
  put(key, value);
}

std::vector<std::string> IniConfig::unusedKeysToReport() const {
  std::vector<std::string> keys;
  for (const std::string& k : unusedKeys()) {
    const std::string section = k.substr(0, k.find('.'));
    const bool known = section == "spp" || section == "rtk" || section == "gss";
    if (!known || entries().at(k).file.empty()) keys.push_back(k);
  }
  return keys;
}

void IniConfig::fail(const std::string& key, const std::string& problem) const {
  const auto it = entries().find(key);
  if (it != entries().end() && !it->second.file.empty())
    throw gnss::InputError(it->second.file, it->second.line, describe(key, problem));
  throw UsageError("--set " + describe(key, problem));
}

}  // namespace gss::app
