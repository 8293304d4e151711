#include "plugin_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "gss/gnss/error.h"

namespace gss::app {

namespace {

std::filesystem::path executableDir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path();
}

std::vector<std::string> candidatePaths(const PluginLocation& where) {
  std::vector<std::string> paths;
  if (const char* env = std::getenv(where.envVariable); env && *env) paths.emplace_back(env);
  const std::filesystem::path exe = executableDir();
  if (!exe.empty()) {
    paths.push_back((exe / ".." / "lib" / "gssrtk" / where.fileName).string());
    paths.push_back((exe / where.fileName).string());
  }
  if (where.buildPath) paths.emplace_back(where.buildPath);
  paths.emplace_back(where.fileName);  // LD_LIBRARY_PATH and the system's library directories
  return paths;
}

}  // namespace

void loadPlugin(const PluginLocation& where, const std::function<bool(void* entry, std::string& whyNot)>& accept) {
  std::string tried;
  for (const std::string& p : candidatePaths(where)) {
    if (p.find('/') != std::string::npos && !std::filesystem::exists(p)) continue;
    void* handle = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      tried += "\n  " + p + ": " + dlerror();
      continue;
    }
    void* entry = dlsym(handle, where.entrySymbol);
    std::string whyNot = std::string("no symbol ") + where.entrySymbol;
    if (entry && accept(entry, whyNot)) return;  // stays loaded
    tried += "\n  " + p + ": " + whyNot;
    dlclose(handle);
  }
  throw gnss::InputError(where.fileName, 0,
                         std::string("cannot load the ") + where.description + " (set " + where.envVariable + "); tried:" + tried);
}

}  // namespace gss::app
