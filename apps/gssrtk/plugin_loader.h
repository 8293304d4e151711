#pragma once
/** @file plugin_loader.h
 *  Loads the CLI's run-time libraries (libgss_obs.so for rawlogs, libgss_plot.so for figures): the
 *  CLI links neither because they bring MRPT (see gss/obs/rawlog_plugin.h). Search order:
 *  $<envVariable>, <exe dir>/../lib/gssrtk/, <exe dir>/, the build tree the executable was built
 *  in, then the dynamic linker's path. A library found stays loaded for the life of the process. */
#include <functional>
#include <string>

namespace gss::app {

/** Where a plugin is looked for and how it is recognised. */
struct PluginLocation {
  const char* fileName;     ///< "libgss_obs.so"
  const char* envVariable;  ///< overrides the search: "GSS_OBS_PLUGIN"
  const char* buildPath;    ///< the library in the build tree, or nullptr
  const char* entrySymbol;  ///< extern "C" function returning the plugin's function table
  const char* description;  ///< for messages: "rawlog plugin"
};

/** Calls `accept` with the entry symbol of each candidate library that has one, until it returns
 *  true (it sets `whyNot` otherwise). Throws gss::gnss::InputError naming every place tried. */
void loadPlugin(const PluginLocation& where, const std::function<bool(void* entry, std::string& whyNot)>& accept);

/** The function table `Api` of a plugin whose entry is `const Api* entry()`, checked to carry
 *  Api::kAbiVersion in its `abiVersion` field. */
template <typename Api>
const Api& loadPluginApi(const PluginLocation& where) {
  const Api* api = nullptr;
  loadPlugin(where, [&](void* entry, std::string& whyNot) {
    using Entry = const Api* (*)();
    const Api* candidate = reinterpret_cast<Entry>(entry)();
    if (candidate && candidate->abiVersion == Api::kAbiVersion) {
      api = candidate;
      return true;
    }
    whyNot = std::string("not a gssrtk ") + where.description + " of ABI version " + std::to_string(Api::kAbiVersion);
    return false;
  });
  return *api;
}

}  // namespace gss::app
