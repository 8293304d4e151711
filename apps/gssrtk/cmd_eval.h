#pragma once
/** @file cmd_eval.h
 *  `gssrtk eval`: statistics of a solution (.pos, ours or rnx2rtkp's) against truth, built on
 *  gss::io::SolutionEvaluator: fix rate, availability, ENU errors (RMS, median, 95th, max) for all,
 *  fixed-only and float-only epochs, wrong fixes; a human table or JSON, and a per-epoch error CSV. */
#include <string>
#include <vector>

#include "gss/io/solution_eval.h"

namespace gss::app {

/** Truth as `gssrtk eval --truth` reads it: one `x y z` line (static), a `gps_week,tow_s,x,y,z`
 *  CSV, or a reference .pos file (its fixed epochs; all epochs if none is fixed). Also used by
 *  `gssrtk plot errors`. Throws gnss::InputError. */
io::TruthTrajectory readTruthFile(const std::string& path, double maxGap_s = io::TruthTrajectory::kDefaultMaxGap_s);

/** Arguments after "eval". Exit codes: 0 ok, 2 usage, 3 input error (unreadable or malformed file,
 *  or no solution epoch with truth), 1 output error. */
int runEval(const std::vector<std::string>& args);
void printEvalHelp();

}  // namespace gss::app
