// gssrtk command-line entry point: dispatches to one subcommand per file (cmd_*.cpp).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli_args.h"
#include "cmd_convert.h"
#include "cmd_degrade.h"
#include "cmd_demo.h"
#include "cmd_eval.h"
#include "cmd_plot.h"
#include "cmd_simulate.h"
#include "commands.h"

namespace {

void printMainHelp() {
  std::printf(
      "usage: gssrtk <command> [options]\n"
      "\n"
      "GNSS RTK post-processing.\n"
      "\n"
      "Commands:\n"
      "  solve      positions from RINEX files or a GNSS rawlog (SPP, RTK filter forward/backward/FBKF,\n"
      "             graph); .pos xyz/llh, CSV, TUM, KML, GeoJSON, NMEA, MRPT outputs; reads RTKLIB .conf\n"
      "  convert    RINEX <-> MRPT rawlog, RINEX <-> Hatanaka compact RINEX\n"
      "  eval       evaluate a solution against truth (fix rate, availability, ENU error statistics)\n"
      "  plot       PNG figures: ENU errors of several solutions, track by Q, satellites/ratio, sky plot\n"
      "  simulate   simulate rover/base observations with truth, or degrade a real recording\n"
      "  degrade    make a real rover recording hard (canyon, NLOS, slips, outages); faults.csv/.json\n"
      "  demo       simulate an urban drive, solve it with every mode (and rnx2rtkp), compare with truth\n"
      "\n"
      "Run 'gssrtk <command> --help' for the options of a command.\n"
      "\n"
      "Examples:\n"
      "  gssrtk solve --mode spp --rover rover.obs --nav base.nav --out rover.pos\n"
      "  gssrtk solve --help\n"
      "  gssrtk demo --out-dir /tmp/demo\n");
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    printMainHelp();
    return gss::app::kExitUsage;
  }
  const std::string& cmd = args.front();
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    printMainHelp();
    return gss::app::kExitOk;
  }
  try {
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    if (cmd == "solve") return gss::app::runSolve(rest);
    if (cmd == "convert") return gss::app::runConvertCommand(argc - 1, argv + 1);
    if (cmd == "simulate") return gss::app::runSimulate(rest);
    if (cmd == "demo") return gss::app::runDemo(rest);
    if (cmd == "eval") return gss::app::runEval(rest);
    if (cmd == "degrade") return gss::app::runDegradeCommand(rest);
    if (cmd == "plot") return gss::app::runPlot(rest);
    std::fprintf(stderr, "gssrtk: unknown command '%s' (see gssrtk --help)\n", cmd.c_str());
    return gss::app::kExitUsage;
  } catch (const std::exception& e) {  // last resort: never crash without a message
    std::fprintf(stderr, "gssrtk: internal error: %s\n", e.what());
    return 1;
  }
}
