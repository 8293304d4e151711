#pragma once
/** @file gss_settings.h
 *  The [gss] section of the configuration (documented key by key in config/default.ini): keys and
 *  their mapping to graph::GssmOptions (`--mode gss`). Unknown [gss] keys are errors. */
#include "gss/graph/gssm_options.h"
#include "ini_config.h"

namespace gss::app {

graph::GssmOptions gssOptionsFromConfig(IniConfig& cfg);
const char* gssSettingsHelp();

}  // namespace gss::app
