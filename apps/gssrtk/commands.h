#pragma once
/** @file commands.h
 *  Subcommands of the gssrtk CLI. Each returns the process exit code (see ExitCode). */
#include <string>
#include <vector>

namespace gss::app {

int runSolve(const std::vector<std::string>& args);
void printSolveHelp();

}  // namespace gss::app
