// bench_eval: one markdown row of statistics of a .pos file against truth, for
// run_side_by_side.sh (the evaluation itself is gss::io::SolutionEvaluator, as in `gssrtk demo`).
//
// usage: bench_eval SOLUTION.pos TRUTH --scenario NAME --solver NAME [--seconds S]
//        bench_eval --header
// TRUTH: `x y z` (static) or a `gps_week,tow_s,x,y,z` CSV. Exit 0, 2 usage, 3 input error.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "gss/gnss/error.h"
#include "gss/io/solution_eval.h"

namespace {

const char* kHeader =
    "| scenario | solver | epochs | fix % | H RMS m | V RMS m | float H RMS m | float V RMS m | wrong fixes | time s |\n"
    "|---|---|---|---|---|---|---|---|---|---|\n";

struct Args {
  std::string pos, truth, scenario, solver;
  double seconds = -1;
};

bool parseArgs(int argc, char** argv, Args& a) {
  std::vector<std::string> plain;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool hasValue = i + 1 < argc;
    if (arg == "--scenario" && hasValue) a.scenario = argv[++i];
    else if (arg == "--solver" && hasValue) a.solver = argv[++i];
    else if (arg == "--seconds" && hasValue) a.seconds = std::atof(argv[++i]);
    else if (arg.rfind("--", 0) == 0) return false;
    else plain.push_back(arg);
  }
  if (plain.size() != 2) return false;
  a.pos = plain[0], a.truth = plain[1];
  return true;
}

std::string row(const Args& a, const gss::io::SolutionStats& st) {
  using gss::io::formatOrDash;
  const bool any = st.all.epochs > 0, anyFloat = st.floating.epochs > 0;
  char buf[512];
  std::snprintf(buf, sizeof buf, "| %s | %s | %zu/%zu | %s | %s | %s | %s | %s | %zu | %s |", a.scenario.c_str(),
                a.solver.c_str(), st.epochsWithSolution, st.referenceEpochs,
                formatOrDash(100.0 * st.fixRate(), 1).c_str(), formatOrDash(st.all.horizontal.rms_m, 3, any).c_str(),
                formatOrDash(st.all.vertical.rms_m, 3, any).c_str(),
                formatOrDash(st.floating.horizontal.rms_m, 3, anyFloat).c_str(),
                formatOrDash(st.floating.vertical.rms_m, 3, anyFloat).c_str(), st.wrongFixes,
                formatOrDash(a.seconds, 2, a.seconds >= 0).c_str());
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--header") {
    std::printf("%s", kHeader);
    return 0;
  }
  Args a;
  if (!parseArgs(argc, argv, a)) {
    std::fprintf(stderr, "usage: bench_eval SOLUTION.pos TRUTH --scenario NAME --solver NAME [--seconds S]\n"
                         "       bench_eval --header\n");
    return 2;
  }
  try {
    const gss::io::TruthTrajectory truth = gss::io::TruthTrajectory::fromFile(a.truth);
    const gss::io::SolutionStats st = gss::io::SolutionEvaluator(truth).evaluate(gss::io::readPosFile(a.pos));
    std::printf("%s\n", row(a, st).c_str());
    return 0;
  } catch (const gss::gnss::InputError& e) {
    std::fprintf(stderr, "bench_eval: %s\n", e.what());
    return 3;
  }
}
