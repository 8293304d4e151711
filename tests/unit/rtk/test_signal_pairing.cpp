// Signal pairing by band: slot -> band per system, one attribute per receiver and band chosen by
// preference (Septentrio L1C / Trimble L1X pair on band 1; L2W preferred over L2X / L2L).
#include <gtest/gtest.h>

#include "gss/rtk/measurement_store.h"

namespace gss::rtk {
namespace {

using gnss::GnssSystem;
using gnss::SignalCode;

TEST(SignalPairing, SlotsFollowRtklibBandOrder) {
  EXPECT_EQ(bandOfSlot(GnssSystem::GPS, 0), '1');
  EXPECT_EQ(bandOfSlot(GnssSystem::GPS, 1), '2');
  EXPECT_EQ(bandOfSlot(GnssSystem::GPS, 2), '5');
  EXPECT_EQ(bandOfSlot(GnssSystem::Galileo, 1), '7');  // E5b
  EXPECT_EQ(bandOfSlot(GnssSystem::Galileo, 2), '5');  // E5a
  EXPECT_EQ(bandOfSlot(GnssSystem::BeiDou, 0), '2');   // B1I
  EXPECT_EQ(bandOfSlot(GnssSystem::BeiDou, 2), '6');   // B3I
  EXPECT_EQ(bandOfSlot(GnssSystem::SBAS, 0), 0);
}

gnss::ObservationEpoch epochWith(const std::vector<std::pair<SignalCode, bool>>& signals) {
  gnss::ObservationEpoch ep;
  gnss::SatelliteObservation s;
  s.sat = gnss::SatId(GnssSystem::GPS, 5);
  s.firstSignal = 0;
  for (const auto& [code, withPhase] : signals) {
    gnss::SignalObservation o;
    o.code = code;
    o.pseudorange_m = 2.1e7;
    if (withPhase) o.carrierPhase_cyc = 1.1e8;
    ep.signals.push_back(o);
  }
  s.numSignals = uint16_t(ep.signals.size());
  ep.satellites.push_back(s);
  return ep;
}

TEST(SignalPairing, PrefersTheAttributeWithPhaseInPreferenceOrder) {
  // Trimble-like: L2W and L2X both present -> W; Septentrio-like: L2W and L2L -> W.
  auto trimble = epochWith({{{'1', 'C'}, true}, {{'2', 'X'}, true}, {{'2', 'W'}, true}});
  EXPECT_EQ(selectBandSignal(trimble, trimble.satellites[0], '2')->code, (SignalCode{'2', 'W'}));
  auto septentrio = epochWith({{{'1', 'C'}, true}, {{'2', 'L'}, true}, {{'2', 'W'}, true}});
  EXPECT_EQ(selectBandSignal(septentrio, septentrio.satellites[0], '2')->code, (SignalCode{'2', 'W'}));
  // Spirent-like: only L2X.
  auto spirent = epochWith({{{'2', 'X'}, true}});
  EXPECT_EQ(selectBandSignal(spirent, spirent.satellites[0], '2')->code, (SignalCode{'2', 'X'}));
  // A preferred attribute without phase loses to a later one with phase.
  auto mixed = epochWith({{{'1', 'C'}, false}, {{'1', 'X'}, true}});
  EXPECT_EQ(selectBandSignal(mixed, mixed.satellites[0], '1')->code, (SignalCode{'1', 'X'}));
  // Code only: the code-only signal is returned; nothing on the band: nullptr.
  auto codeOnly = epochWith({{{'5', 'Q'}, false}});
  EXPECT_EQ(selectBandSignal(codeOnly, codeOnly.satellites[0], '5')->code, (SignalCode{'5', 'Q'}));
  EXPECT_EQ(selectBandSignal(codeOnly, codeOnly.satellites[0], '2'), nullptr);
}

}  // namespace
}  // namespace gss::rtk
