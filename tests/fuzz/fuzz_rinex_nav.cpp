// libFuzzer target: the RINEX navigation reader must reject any input with InputError, never crash,
// hang or produce a non-finite satellite state from what it accepted.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/rinex_nav.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace gss::gnss;
  NavigationData nav;
  try {
    MemoryLineReader reader(reinterpret_cast<const char*>(data), size, "fuzz.nav");
    readRinexNav(reader, nav);
  } catch (const InputError&) {
    return 0;
  }
  // Whatever was accepted must evaluate to finite states around its reference times.
  const EphemerisStore store(nav);
  SatelliteState st;
  for (const auto& k : nav.kepler)
    if (store.satelliteState(k.sat, k.toe + 60.0, st) && !(st.pos_m.allFinite() && std::isfinite(st.clockBias_s)))
      std::abort();
  for (const auto& g : nav.glonass)
    if (store.satelliteState(g.sat, g.toe + 60.0, st) && !(st.pos_m.allFinite() && std::isfinite(st.clockBias_s)))
      std::abort();
  return 0;
}
