#include "gss/rtk/measurement_store.h"

#include <algorithm>

namespace gss::rtk {

void MeasurementStore::append(const EpochRecord& rec, const SatelliteRecord* first, const SatelliteRecord* last) {
  EpochRecord r = rec;
  r.firstSat = uint32_t(sats.size());
  r.numSats = uint16_t(last - first);
  sats.insert(sats.end(), first, last);
  epochs.push_back(r);
}

void MeasurementStore::dropBefore(std::size_t e) {
  const std::size_t drop = std::min(e, size()) - std::min(e, dropped_);
  if (drop == 0 || drop < kMinDrop || drop < epochs.size() - drop) return;
  const std::size_t kept = epochs.size() - drop;
  const uint32_t firstKeptSat = kept ? epochs[drop].firstSat : uint32_t(sats.size());
  sats.erase(sats.begin(), sats.begin() + long(firstKeptSat));
  epochs.erase(epochs.begin(), epochs.begin() + long(drop));
  for (EpochRecord& r : epochs) r.firstSat -= firstKeptSat;
  dropped_ += drop;
}

}  // namespace gss::rtk
