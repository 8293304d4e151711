#pragma once
/** @file spp_settings.h
 *  The [spp] section of the configuration: keys, defaults and their mapping to SppOptions.
 *  Precedence: built-in defaults < --config file < --set < dedicated flags (--elmask, --systems). */
#include <string>

#include "gss/gnss/spp.h"
#include "ini_config.h"

namespace gss::app {

/** Reads every [spp] key present (unknown [spp] keys are errors: they are likely typos). */
gnss::SppOptions sppOptionsFromConfig(IniConfig& cfg);
/** Help text listing the keys. */
const char* sppSettingsHelp();

}  // namespace gss::app
