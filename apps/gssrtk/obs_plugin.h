#pragma once
/** @file obs_plugin.h
 *  Loads libgss_obs.so (MRPT rawlog support) on first use; see gss/obs/rawlog_plugin.h for why the
 *  CLI does not link it. Search order (plugin_loader.h): $GSS_OBS_PLUGIN, <exe dir>/../lib/gssrtk/,
 *  <exe dir>/, the build tree the executable was built in, then the dynamic linker's path. */
#include "gss/obs/rawlog_plugin.h"

namespace gss::app {

/** The plugin's API; throws gss::gnss::InputError (naming every place tried) when it cannot load. */
const obs::RawlogPluginApi& rawlogPlugin();

}  // namespace gss::app
