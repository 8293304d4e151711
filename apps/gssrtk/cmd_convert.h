#pragma once
/** @file cmd_convert.h
 *  `gssrtk convert`: RINEX <-> rawlog, RINEX <-> compact RINEX (Hatanaka). */

namespace gss::app {

/** argv[0] is "convert". Returns the exit code: 0 ok, 2 usage, 3 input error ("file:line: problem"
 *  printed), 1 when an output cannot be written. */
int runConvertCommand(int argc, char** argv);
void printConvertHelp();

}  // namespace gss::app
