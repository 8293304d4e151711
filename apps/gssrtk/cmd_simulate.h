#pragma once
/** @file cmd_simulate.h
 *  `gssrtk simulate`: scenario simulation (rover + base RINEX, nav, truth, fault list) and the
 *  degrader of real rover recordings (--degrade). */
#include <string>
#include <vector>

namespace gss::app {

/** Arguments after "simulate". Exit codes: 0 ok, 2 usage, 3 input error, 1 output error.
 *  `command` names the command in messages: "degrade" (cmd_degrade.cpp) requires --degrade and
 *  refuses the simulation-only options. */
int runSimulate(const std::vector<std::string>& args, const char* command = "simulate");
void printSimulateHelp();

}  // namespace gss::app
