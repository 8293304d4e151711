#pragma once
/** @file rtk_settings.h
 *  The [rtk] section of the configuration (documented key by key in config/default.ini): keys,
 *  defaults and their mapping to rtk::RtkOptions. Precedence: built-in defaults < --config file <
 *  --set < dedicated flags (--elmask, --systems, --freqs, --ratio, --armode). */
#include "gss/rtk/rtk_options.h"
#include "ini_config.h"

namespace gss::app {

/** Reads every [rtk] key present (unknown [rtk] keys are errors: they are likely typos). */
rtk::RtkOptions rtkOptionsFromConfig(IniConfig& cfg);
const char* rtkSettingsHelp();

}  // namespace gss::app
