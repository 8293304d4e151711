#pragma once
/** @file cmd_demo.h
 *  `gssrtk demo`: simulates a 10-minute urban drive (the built-in urban-canyon preset, fixed seed),
 *  solves it with every implemented `gssrtk solve` mode (in process, through the same runSolve the
 *  CLI uses) and with `rnx2rtkp -c` when installed, and prints a side-by-side table against truth.
 *  Everything (scenario, RINEX, .pos files, logs, demo-summary.md) is written to the output folder. */
#include <string>
#include <vector>

namespace gss::app {

/** Arguments after "demo". Exit codes: 0 ok, 2 usage, 3 input error, 1 output or solver failure. */
int runDemo(const std::vector<std::string>& args);
void printDemoHelp();

}  // namespace gss::app
