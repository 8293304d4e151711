#include "obs_plugin.h"

#include "plugin_loader.h"

namespace gss::app {

namespace {
constexpr PluginLocation kObsPlugin = {"libgss_obs.so", "GSS_OBS_PLUGIN",
#ifdef GSS_OBS_PLUGIN_BUILD_PATH
                                       GSS_OBS_PLUGIN_BUILD_PATH,
#else
                                       nullptr,
#endif
                                       "gss_obs_rawlog_plugin_api", "rawlog plugin"};
}  // namespace

const obs::RawlogPluginApi& rawlogPlugin() {
  static const obs::RawlogPluginApi& api = loadPluginApi<obs::RawlogPluginApi>(kObsPlugin);
  return api;
}

}  // namespace gss::app
