#include "obs_plugin.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "gss/gnss/error.h"

namespace gss::app {

namespace {
constexpr const char* kPluginName = "libgss_obs.so";

std::filesystem::path executableDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path();
}

std::vector<std::string> candidatePaths() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("GSS_OBS_PLUGIN"); env && *env) paths.emplace_back(env);
  const std::filesystem::path exe = executableDir();
  if (!exe.empty()) {
    paths.push_back((exe / ".." / "lib" / "gssrtk" / kPluginName).string());
    paths.push_back((exe / kPluginName).string());
  }
#ifdef GSS_OBS_PLUGIN_BUILD_PATH
  paths.emplace_back(GSS_OBS_PLUGIN_BUILD_PATH);
#endif
  paths.emplace_back(kPluginName);  // LD_LIBRARY_PATH and the system's library directories
  return paths;
}

const obs::RawlogPluginApi* load() {
  std::string tried;
  for (const std::string& p : candidatePaths()) {
    if (p.find('/') != std::string::npos && !std::filesystem::exists(p)) continue;
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      tried += "\n  " + p + ": " + dlerror();
      continue;
    }
    using Entry = const obs::RawlogPluginApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "gss_obs_rawlog_plugin_api"));
    const obs::RawlogPluginApi* api = entry ? entry() : nullptr;
    if (api && api->abiVersion == obs::RawlogPluginApi::kAbiVersion) return api;  // stays loaded
    tried += "\n  " + p + ": not a gssrtk rawlog plugin of ABI version " + std::to_string(obs::RawlogPluginApi::kAbiVersion);
    dlclose(handle);
  }
  throw gnss::InputError(kPluginName, 0, "cannot load the rawlog plugin (set GSS_OBS_PLUGIN); tried:" + tried);
}
}  // namespace

const obs::RawlogPluginApi& rawlogPlugin() {
  static const obs::RawlogPluginApi* api = load();
  return *api;
}

}  // namespace gss::app
