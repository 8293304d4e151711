#pragma once
// The filter options of the graph tests on the synthetic sessions (tests/unit/rtk/synthetic_session.h:
// a static rover, continuous AR, no Doppler slip test: the sessions have no Doppler).
#include "gss/rtk/rtk_options.h"

namespace gss::graph::test_support {

inline rtk::RtkOptions syntheticSessionFilterOptions() {
  rtk::RtkOptions o;
  o.positionModel = rtk::PositionModel::Static;
  o.arMode = rtk::ArMode::Continuous;
  o.slipDoppler_cyc = 0;
  o.innovationTestAlpha = 0;  // as `--mode gss` runs its forward pass (gss.filter_innovation_test off)
  return o;
}

}  // namespace gss::graph::test_support
