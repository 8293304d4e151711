// libFuzzer target: the Hatanaka (compact RINEX) decoder, alone and feeding the observation reader.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "gss/gnss/hatanaka.h"
#include "gss/gnss/rinex_obs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace gss::gnss;
  const char* text = reinterpret_cast<const char*>(data);
  try {
    CrxDecoder decoder(std::make_unique<MemoryLineReader>(text, size, "fuzz.crx"));
    std::string line;
    for (int i = 0; i < 1000000 && decoder.getLine(line); ++i) {
    }
  } catch (const InputError&) {
  }
  try {
    RinexObsReader reader(std::make_unique<CrxDecoder>(std::make_unique<MemoryLineReader>(text, size, "fuzz.crx")));
    ObservationEpoch epoch;
    for (int i = 0; i < 100000 && reader.next(epoch); ++i) {
    }
  } catch (const InputError&) {
  }
  return 0;
}
