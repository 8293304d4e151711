#include "rtk_run.h"

#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <optional>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/error.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/graph/gssm_segments.h"
#include "gss/graph/gssm_solver.h"
#include "gss/graph/gssm_window_stream.h"
#include "gss/io/pos_writer.h"
#include "gss/rtk/fbkf_combiner.h"
#include "gss/rtk/measurement_builder.h"
#include "gss/rtk/rtk_processor.h"
#include "gss/rtk/slip_detector.h"
#include "gss_settings.h"
#include "progress_meter.h"
#include "rtk_settings.h"
#include "sat_status_writer.h"
#include "solve_inputs.h"
#include "solution_outputs.h"

namespace gss::app {

namespace {

/** A progress or summary message: stderr unless --quiet (errors are printed regardless). */
[[gnu::format(printf, 2, 3)]] void info(const SolveArgs& a, const char* fmt, ...) {
  if (a.quiet) return;
  std::va_list args;
  va_start(args, fmt);
  std::vfprintf(stderr, fmt, args);
  va_end(args);
}

rtk::RtkOptions resolveOptions(const SolveArgs& a, IniConfig& cfg) {
  rtk::RtkOptions o = rtkOptionsFromConfig(cfg);
  if (a.elmask_deg) o.elevationMask_rad = *a.elmask_deg * gnss::kDegToRad;
  if (a.systems) gnss::parseSystemMask(*a.systems, o.systems);
  if (a.freqs) o.numFrequencies = *a.freqs;
  if (a.ratio) o.ratioThreshold = *a.ratio;
  if (a.armode) rtk::parseArMode(a.armode->c_str(), o.arMode);
  for (const std::string& k : cfg.unusedKeysToReport())
    info(a, "gssrtk solve: note: setting %s is not used by mode %s\n", k.c_str(), a.mode.c_str());
  return o;
}

Eigen::Vector3d basePosition(const SolveArgs& a, const gnss::EpochSource& base) {
  if (a.basePosition_m) return *a.basePosition_m;
  if (!base.header().hasApproxPosition || base.header().approxPosition_m.norm() < 6.0e6)
    throw gnss::InputError(base.fileName(), 0, "no base position: give --base-pos X,Y,Z or --base-llh LAT,LON,H");
  std::fprintf(stderr, "gssrtk solve: warning: base position taken from the APPROX POSITION XYZ of %s\n",
               base.fileName().c_str());
  return base.header().approxPosition_m;
}

io::PosHeader makeHeader(const SolveArgs& a, const SolveInputs& in, const rtk::RtkOptions& o,
                         const Eigen::Vector3d& basePos) {
  io::PosHeader h;
  h.program = "gssrtk 0.1.0";
  h.inputFiles = in.inputFiles;
  h.mode = o.positionModel == rtk::PositionModel::Static ? "static" : "kinematic";
  char buf[160];
  std::snprintf(buf, sizeof buf, "solution  : %s", a.mode.c_str());
  h.options.push_back(buf);
  std::snprintf(buf, sizeof buf, "freqs     : %d", o.numFrequencies);
  h.options.push_back(buf);
  std::snprintf(buf, sizeof buf, "elev mask : %.1f deg", o.elevationMask_rad * gnss::kRadToDeg);
  h.options.push_back(buf);
  h.options.push_back("navi sys  : " + gnss::systemMaskToString(o.systems));
  std::snprintf(buf, sizeof buf, "amb res   : %s, ratio %.1f", rtk::toString(o.arMode), o.ratioThreshold);
  h.options.push_back(buf);
  h.options.push_back(std::string("ionos opt : ") + (o.useIonosphere ? "broadcast" : "off"));
  h.options.push_back(std::string("tropo opt : ") + (o.useTroposphere ? "saastamoinen" : "off"));
  std::snprintf(buf, sizeof buf, "ref pos   : %.4f %.4f %.4f", basePos.x(), basePos.y(), basePos.z());
  h.options.push_back(buf);
  return h;
}

/** What the solutions of a run counted (closing summary). */
struct SolutionCounts {
  std::size_t written = 0, fixed = 0, floats = 0, disagree = 0;
  void add(const rtk::CombinedEpoch& c) {
    fixed += c.status == rtk::EpochStatus::Fixed;
    floats += c.status == rtk::EpochStatus::Float;
    disagree += c.disagreement;
  }
};

/** Writes one solution to every --out (epochs without a solution are not written). */
void writeSolution(io::SolutionOutputSet& out, const rtk::CombinedEpoch& c) {
  if (c.status == rtk::EpochStatus::None) return;
  io::PosRecord r;
  r.time = c.time;
  r.position_m = c.position_m;
  r.covariance_m2 = c.covariance_m2;
  r.quality = c.status == rtk::EpochStatus::Fixed ? io::SolutionQuality::Fix : io::SolutionQuality::Float;
  r.numSatellites = c.numSats;
  r.ratio = c.ratio;
  out.write(r);
}

/** Commits every --out only when there is a solution; returns the records written. */
std::size_t commitOutputs(io::SolutionOutputSet& out) {
  if (out.recordsWritten() > 0) out.commitAll();
  return out.recordsWritten();
}

/** Writes every --out from the same records; commits them all only when there is a solution. */
std::size_t writePos(const SolveArgs& a, const io::PosHeader& h, const std::vector<rtk::CombinedEpoch>& sol,
                     const Eigen::Vector3d& basePos) {
  io::SolutionOutputSet out = openSolutionOutputs(a, h, basePos);
  for (const rtk::CombinedEpoch& c : sol) writeSolution(out, c);
  return commitOutputs(out);
}

void printPass(const SolveArgs& a, const char* name, const rtk::FilterStats& s) {
  // Fix rate among the epochs with a solution (FilterStats::floatEpochs counts the fixed ones too).
  const double fixPct = s.floatEpochs ? 100.0 * double(s.fixedEpochs) / double(s.floatEpochs) : 0.0;
  info(a,
               "gssrtk solve: %s: %zu epochs, %zu float, %zu fixed (%.1f %%), %zu without solution; rejected "
               "%zu phase / %zu code DDs; %zu bias resets (%zu by the post-fit and innovation tests; the innovation test "
               "removed %zu rows), %zu holds, %zu restarts from SPP after losing track, %zu of the position for its variance; partial AR left out %zu satellites for "
               "their fixed-state residuals\n",
               name, s.epochs, s.floatEpochs - s.fixedEpochs, s.fixedEpochs, fixPct, s.noSolution,
               s.rejectedPhase, s.rejectedCode, s.biasResets, s.postfitResets, s.innovationTestRemovals, s.holds,
               s.lostResets, s.largeVarianceResets, s.fixResidualExclusions);
}

/** The reading summary: pairing, SPP, arcs and slips, the store's size. */
void printReadSummary(const SolveArgs& a, const rtk::BuildStats& bs, std::size_t arcs, const rtk::SlipCounts& sc,
                      std::size_t storeBytes, const char* storeNote) {
  info(a,
               "gssrtk solve: %zu rover epochs, %zu paired with the base (%zu before the base, %zu base too old), "
               "%zu without SPP; %zu arcs (slips: LLI %zu, gap %zu, GF %zu, MW %zu, Doppler %zu, GF window %zu); store %.1f MB%s\n",
               bs.roverEpochs, bs.pairedEpochs, bs.noBase, bs.baseTooOld, bs.sppFailed, arcs, sc.lli, sc.gap,
               sc.geometryFree, sc.melbourneWubbena, sc.doppler, sc.geometryFreeWindow, double(storeBytes) / 1e6, storeNote);
}

void printWindowSummary(const SolveArgs& a, int window, double filter_s, double window_s, const graph::WindowReport& r) {
  info(a,
       "gssrtk solve: gss-window: window %d epochs; filter %.3f s, window %.3f s (build %.3f, solve %.3f, AR %.3f, "
       "output %.3f, marginalise %.3f); %zu slides, %zu solves / %zu LM iterations; at most %zu unknowns, prior of %zu, "
       "%zu active arcs; %zu arcs split; %zu arcs fixed (%zu LAMBDA calls); gauge hand-overs %zu, lattice merges %zu; %zu epochs fixed "
       "(%zu more left float by the fixed-DD residual test)\n",
       window, filter_s, window_s, r.build_s, r.solve_s, r.ar_s, r.output_s, r.marginalise_s, r.marginalisations,
       r.solves, r.iterations, r.maxUnknowns, r.maxPriorDimension, r.maxActiveArcs, r.arcSplits, r.arcsFixed, r.lambdaCalls,
       r.handovers, r.latticeMerges, r.fixedEpochs, r.residualTestFloats);
}

/** Closing summary (percentages of the rover epochs paired with the base), input warnings, exit code. */
int finishRun(const SolveArgs& a, std::size_t epochs, const SolutionCounts& n, double secs, gnss::EpochSource& rover,
              gnss::EpochSource& base) {
  const double pct = epochs ? 100.0 / double(epochs) : 0.0;
  info(a, "gssrtk solve: %s: %zu epochs, %zu solutions written, %zu fixed (%.1f %%), %zu float (%.1f %%), %zu without "
          "solution%s; %.3f s (%.0f epochs/s)\n",
       a.mode.c_str(), epochs, n.written, n.fixed, pct * double(n.fixed), n.floats, pct * double(n.floats),
       epochs - std::min(epochs, n.written),
       n.disagree ? (", " + std::to_string(n.disagree) + " forward/backward fix disagreements").c_str() : "", secs,
       secs > 0 ? double(epochs) / secs : 0.0);
  const std::string w = rover.warnings().summary() + base.warnings().summary();
  if (!w.empty()) info(a, "gssrtk solve: input warnings:\n%s\n", w.c_str());
  if (n.written == 0) {
    std::fprintf(stderr, "gssrtk solve: no solution at all; %s not written\n", a.out.c_str());
    return kExitNoSolution;
  }
  return kExitOk;
}

/** The forward pass with the details the graph reads (bias records, rejections, fixes), its
 *  progress meter and summary line; its wall time in filter_s. `afterEpoch` (optional) sees the
 *  trajectory as it grows. */
rtk::FilterTrajectory forwardWithDetails(const SolveArgs& a, const rtk::RtkOptions& opt, const rtk::MeasurementStore& store,
                                         const std::vector<rtk::ArcInfo>& arcs, double& filter_s,
                                         const rtk::EpochObserver& afterEpoch = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  rtk::FilterStats sf;
  rtk::FilterTrajectory tf = [&] {
    ProgressMeter meter("gssrtk solve: forward", store.size(), "epochs", a.quiet);
    return rtk::runPass(opt, store, arcs, rtk::PassDirection::Forward, &sf, rtk::TrajectoryDetail::Graph, afterEpoch,
                        [&](std::size_t n) { meter.update(n); });
  }();
  filter_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printPass(a, "forward", sf);
  return tf;
}

/** `--mode gss`: the global graph on the forward pass (run with details), with a stage summary.
 *  A long session's segments are solved while the pass goes on (graph::SegmentedGssmSolver): the
 *  graph's time is then what is left after the pass. */
std::vector<rtk::CombinedEpoch> runGssm(const SolveArgs& a, const rtk::RtkOptions& opt, const graph::GssmOptions& gopt,
                                        const rtk::MeasurementStore& store, const std::vector<rtk::ArcInfo>& arcs,
                                        graph::GssmStatusSink statusSink) {
  using Clock = std::chrono::steady_clock;
  double filter_s = 0;
  graph::SegmentedGssmSolver solver(opt, gopt, store, arcs);
  if (statusSink) solver.setStatusSink(std::move(statusSink));
  rtk::EpochObserver handOver;
  if (solver.numSegments() > 1) handOver = [&solver](const rtk::FilterTrajectory& t, const rtk::TrajectoryEpoch&) { solver.epochDone(t); };
  const rtk::FilterTrajectory tf = forwardWithDetails(a, opt, store, arcs, filter_s, handOver);
  auto t0 = Clock::now();
  std::vector<rtk::CombinedEpoch> sol = solver.finish(tf);
  const double graph_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const graph::GssmReport& r = solver.report();
  const std::string segments =
      r.segments > 1 ? " in " + std::to_string(r.segments) + " segments (the largest " + std::to_string(r.largestUnknowns) +
                           "; solved alongside the filter, the graph time is what was left after it)"
                     : std::string();
  info(a,
               "gssrtk solve: gss: filter %.3f s, graph %.3f s (build %.3f = gauge %.3f + graph %.3f + pattern %.3f, solve %.3f "
               "= analyse %.3f + assemble %.3f + factorize %.3f + solves %.3f + rest, AR %.3f, marginals %.3f); "
               "%zu unknowns%s (nnz(L) %.2fM / %.0f Mflop, %s), %zu positions, %zu arcs in %zu components, %zu arcs fixed in %d AR rounds "
               "(%d LAMBDA calls), %d solves (%d in place) / %d LM iterations (%d assemblies, %d factorisations); %zu arc splits; post-fit test removed %zu phase / %zu code SDs; "
               "%zu SDs of the filter's gate rejections readmitted; %zu epochs fixed (%zu more left float by the fixed-DD residual test, %zu as runs shorter than %d)\n",
               filter_s, graph_s, r.build_s, r.gauge_s, r.graph_s, r.pattern_s, r.solve_s, r.analyze_s, r.assemble_s,
               r.factorize_s, r.linearSolve_s, r.ar_s, r.marginals_s, r.unknowns, segments.c_str(),
               r.factorNonZeros * 1e-6, r.factorFlops * 1e-6, graph::cholmodOrderingName(r.factorOrdering), r.positions, r.arcs,
               r.components, r.arcsFixed, r.arRounds, r.lambdaCalls, r.solves, r.refreshes, r.iterations, r.assemblies, r.factorizations, r.arcSplits, r.excludedPhase,
               r.excludedCode, r.readmitted, r.fixedEpochs, r.residualTestFloats, r.shortRunFloats, gopt.fixedMinRun);
  return sol;
}

/** `--mode gss-window`, streamed: the paired epochs go through slip detection, the forward filter
 *  and the window as they are read, 64 at a time (graph::WindowStream), and every solution leaving
 *  the window is written at once (to the outputs' temporary files, committed at the end): memory
 *  stays flat however long the file. */
int runGssWindowStream(const SolveArgs& a, const rtk::RtkOptions& opt, const graph::GssmOptions& gopt,
                       const SolveInputs& in, rtk::MeasurementBuilder& builder, const Eigen::Vector3d& basePos,
                       std::chrono::steady_clock::time_point t0) {
  using Clock = std::chrono::steady_clock;
  gnss::EpochSource &rover = *in.rover, &base = *in.base;
  io::SolutionOutputSet out = openSolutionOutputs(a, makeHeader(a, in, opt, basePos), basePos);
  // --sat-status: opened before the reading (a bad path fails at once), one position's lines as it
  // leaves the window, published only together with the outputs.
  std::optional<SatStatusWriter> satStatus;
  if (!a.satStatus.empty()) satStatus.emplace(a.satStatus, SatStatusLayout::Rtk);
  SolutionCounts n;
  rtk::MeasurementStore store;
  builder.start(store);
  const int window = a.window ? *a.window : gopt.windowEpochs;
  graph::WindowStream stream(opt, gopt, store, window, [&](const rtk::CombinedEpoch& c) {
    n.add(c);
    writeSolution(out, c);
  });
  if (satStatus) stream.setStatusSink([&](const graph::GssmEpochStatus& e) { satStatus->write(stream.arcs(), e); });
  {
    ProgressMeter meter("gssrtk solve: gss-window", 0, "epochs", a.quiet);
    constexpr std::size_t kBlock = 64;  // epochs per stage pass: each stage's working set stays in cache
    while (builder.readEpoch(rover, base, store)) {
      if (store.size() % kBlock == 0) stream.process();
      meter.update(builder.stats().roverEpochs);
    }
    stream.finish();
  }
  printReadSummary(a, builder.stats(), stream.numArcs(), stream.slipCounts(), stream.peakStoreBytes(),
                   " (rolling, at most)");
  if (store.size() == 0) {
    std::fprintf(stderr, "gssrtk solve: no rover epoch paired with a base epoch; %s not written\n", a.out.c_str());
    return kExitNoSolution;
  }
  printPass(a, "forward", stream.filterStats());
  // The window's time: the sum of its stage timers (reading, slips and filter interleave with it).
  const graph::WindowReport& r = stream.report();
  printWindowSummary(a, window, stream.filterSeconds(), r.build_s + r.solve_s + r.ar_s + r.output_s + r.marginalise_s, r);
  if (satStatus) satStatus->finish();  // a write error fails the run before the outputs are committed
  n.written = commitOutputs(out);
  if (satStatus && n.written > 0) satStatus->publish();
  return finishRun(a, store.size(), n, std::chrono::duration<double>(Clock::now() - t0).count(), rover, base);
}

}  // namespace

int runRtk(const SolveArgs& a, IniConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.base.empty() && a.rawlog.empty()) throw UsageError("--mode " + a.mode + " needs --base FILE");
  const bool gss = a.mode == "gss", gssWindow = a.mode == "gss-window";
  const graph::GssmOptions gopt = gss || gssWindow ? gssOptionsFromConfig(cfg) : graph::GssmOptions{};  // before the unused-key notes
  const rtk::RtkOptions opt = [&] {
    rtk::RtkOptions o = resolveOptions(a, cfg);
    if ((gss || gssWindow) && !gopt.filterInnovationTest) o.innovationTestAlpha = 0;  // the graph tests the rows itself
    return o;
  }();
  const SolveInputs in = openSolveInputs(a, true);
  const gnss::EphemerisStore eph(in.nav);
  if (eph.size() == 0) throw gnss::InputError(in.navigationName, 0, "no usable broadcast ephemeris");
  gnss::EpochSource &rover = *in.rover, &base = *in.base;
  const Eigen::Vector3d basePos = basePosition(a, base);

  rtk::MeasurementBuilder builder(opt, eph, basePos);
  if (gssWindow) return runGssWindowStream(a, opt, gopt, in, builder, basePos, t0);
  rtk::MeasurementStore store;
  // --sat-status (gss-window: runGssWindowStream): opened before the reading so that a bad path fails
  // at once; the passes stream their lines into it (gss: the graph's, at its end); published only
  // together with the .pos.
  std::optional<SatStatusWriter> satStatus;
  rtk::EpochObserver observe;
  if (!a.satStatus.empty()) {
    satStatus.emplace(a.satStatus, SatStatusLayout::Rtk);
    if (!gss) observe = [&](const rtk::FilterTrajectory& t, const rtk::TrajectoryEpoch& te) { satStatus->write(store, t, te); };
  }
  {
    ProgressMeter meter("gssrtk solve: reading", 0, "epochs", a.quiet);
    builder.build(rover, base, store, [&](std::size_t n) { meter.update(n); });
  }
  rtk::SlipDetector slips(opt);
  const std::vector<rtk::ArcInfo> arcs = slips.run(store);
  printReadSummary(a, builder.stats(), arcs.size(), slips.counts(), store.bytesUsed(), "");
  if (store.size() == 0) {
    std::fprintf(stderr, "gssrtk solve: no rover epoch paired with a base epoch; %s not written\n", a.out.c_str());
    return kExitNoSolution;
  }
  const bool fwd = a.mode == "forward" || a.mode == "fbkf", bwd = a.mode == "backward" || a.mode == "fbkf";
  rtk::FilterTrajectory tf, tb;
  rtk::FilterStats sf, sb;
  if (fwd) {
    ProgressMeter meter("gssrtk solve: forward", store.size(), "epochs", a.quiet);
    tf = rtk::runPass(opt, store, arcs, rtk::PassDirection::Forward, &sf, observe, [&](std::size_t n) { meter.update(n); });
    meter.finish();
    printPass(a, "forward", sf);
  }
  if (bwd) {
    ProgressMeter meter("gssrtk solve: backward", store.size(), "epochs", a.quiet);
    tb = rtk::runPass(opt, store, arcs, rtk::PassDirection::Backward, &sb, observe, [&](std::size_t n) { meter.update(n); });
    meter.finish();
    printPass(a, "backward", sb);
  }
  const rtk::FbkfRules rules{opt.fbkfFixFloatChi2, opt.fbkfFloatFloatChi2, opt.fbkfCombineVelocity};
  graph::GssmStatusSink gssStatus;  // gss: the graph's lines, after its solve (the forward pass writes none)
  if (gss && satStatus) gssStatus = [&](const graph::GssmEpochStatus& e) { satStatus->write(arcs, e); };
  const std::vector<rtk::CombinedEpoch> sol = gss               ? runGssm(a, opt, gopt, store, arcs, gssStatus)
                                              : fwd && bwd      ? rtk::combineTrajectories(tf, tb, rules)
                                                                : rtk::singlePass(fwd ? tf : tb);
  SolutionCounts n;
  for (const auto& c : sol) n.add(c);
  if (satStatus) satStatus->finish();  // a write error fails the run before the .pos is committed
  n.written = writePos(a, makeHeader(a, in, opt, basePos), sol, basePos);
  if (satStatus && n.written > 0) satStatus->publish();
  return finishRun(a, store.size(), n, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                   rover, base);
}

}  // namespace gss::app
