#pragma once
/** @file rinex_obs_layout.h
 *  How the observation fields of one system's records map onto signals (internal to gss_gnss,
 *  shared by the RINEX observation reader and writer). Built once per header (and again after a
 *  header event), so that the per-epoch code does table look-ups only. */
#include <cstdint>
#include <string>
#include <vector>

#include "gss/gnss/signal.h"

namespace gss::gnss::rinex {

/** Field i of a record: which signal of the satellite it feeds, and with which kind of value. */
struct ObsField {
  int16_t signal = -1;  ///< index into ObsLayout::codes(); -1: ignored (channel, unknown type)
  ObsKind kind = ObsKind::Unknown;
};

class ObsLayout {
 public:
  /** From RINEX 3 type names ("C1C", "L2W", ...) in record order. Entries that are not a
   *  C/L/D/S type with a band digit and an attribute letter (Septentrio "X1", "" for RINEX 2
   *  types without a RINEX 3 equivalent) become ignored fields. */
  void build(const std::vector<std::string>& rinex3Types);
  void clear() { fields_.clear(); codes_.clear(); }

  const std::vector<ObsField>& fields() const { return fields_; }
  /** The distinct signals, in order of their first field. */
  const std::vector<SignalCode>& codes() const { return codes_; }
  bool empty() const { return codes_.empty(); }

 private:
  std::vector<ObsField> fields_;
  std::vector<SignalCode> codes_;
};

/** True for a RINEX 3 observation type that the layout maps to a signal value. */
bool isSignalObsType(const std::string& type);

}  // namespace gss::gnss::rinex
