#pragma once
// The filter options of the graph tests on the synthetic sessions (tests/unit/rtk/synthetic_session.h:
// a static rover, continuous AR, no Doppler slip test: the sessions have no Doppler).
#include "gss/rtk/rtk_options.h"
#include "gss/rtk/rtk_processor.h"
#include "gss/rtk/slip_detector.h"

namespace gss::graph::test_support {

inline rtk::RtkOptions syntheticSessionFilterOptions() {
  rtk::RtkOptions o;
  o.positionModel = rtk::PositionModel::Static;
  o.arMode = rtk::ArMode::Continuous;
  o.slipDoppler_cyc = 0;
  o.innovationTestAlpha = 0;  // as `--mode gss` runs its forward pass (gss.filter_innovation_test off)
  return o;
}

/** 2 cm more rover phase on G07 L1 at `epoch` of a built session `p` (p.s.store, p.arcs,
 *  p.forward), then its arcs and the forward pass without the phase gate, so that the error stays in
 *  its group (the --sat-status tests look for it there); returns the filter options used. */
template <class Prepared>
rtk::RtkOptions addPhaseErrorAndRunForward(Prepared& p, std::size_t epoch) {
  for (rtk::SatelliteRecord* s = p.s.store.begin(epoch); s != p.s.store.end(epoch); ++s)
    if (s->sat.prn == 7) s->slot[0].roverPhase_cyc += 0.02 / s->wavelength_m(0);
  rtk::RtkOptions o = syntheticSessionFilterOptions();
  o.phaseGateSigmas = 0;
  rtk::SlipDetector d(o);
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  return o;
}

}  // namespace gss::graph::test_support
