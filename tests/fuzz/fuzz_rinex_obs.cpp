// libFuzzer target: the RINEX observation reader must reject any input with InputError, never
// crash, hang or read out of bounds.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "gss/gnss/rinex_obs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace gss::gnss;
  try {
    RinexObsReader reader(std::make_unique<MemoryLineReader>(reinterpret_cast<const char*>(data), size, "fuzz.obs"));
    ObservationEpoch epoch;
    for (int i = 0; i < 100000 && reader.next(epoch); ++i) {
    }
  } catch (const InputError&) {
  }
  return 0;
}
