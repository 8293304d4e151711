#pragma once
/** @file rinex_obs_writer.h
 *  RINEX 3.04 observation writer. The header is written from the fields of a RinexObsHeader (not
 *  from its verbatim lines), the epochs from ObservationEpoch records. Output goes to `path.tmp`
 *  and is renamed to `path` by close(), so a crash or an exception never leaves a partial file
 *  under the final name.
 *
 *  Conventions: epoch tags and TIME OF FIRST OBS are written in GPS time (the reader converts any
 *  file's time system to GPST); only the observation types of header.obsTypes that are RINEX 3
 *  C/L/D/S types are written, in that order; LLI is written on the phase field, SSI on every
 *  field of the signal. */
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "gss/gnss/observation.h"
#include "gss/gnss/rinex_obs.h"

namespace gss::gnss {

class RinexObsWriter {
 public:
  /** Creates `path`.tmp; throws std::runtime_error if it cannot be created. */
  RinexObsWriter(const std::string& path, const RinexObsHeader& header);
  /** Without close(): the temporary file is removed. */
  ~RinexObsWriter();
  RinexObsWriter(const RinexObsWriter&) = delete;
  RinexObsWriter& operator=(const RinexObsWriter&) = delete;

  /** Appends one epoch (the header goes out before the first one). Throws std::runtime_error on
   *  a write error. */
  void write(const ObservationEpoch& epoch);
  /** Flushes and renames `path`.tmp to `path`; throws std::runtime_error on failure. */
  void close();

  std::size_t epochsWritten() const { return epochsWritten_; }
  /** Values not written: beyond the F14.3 range, or of a signal the header has no type for. */
  std::size_t valuesDropped() const { return valuesDropped_; }

 private:
  void writeHeader(const ObservationEpoch* firstEpoch);
  void headerLine(const std::string& content, const char* label);
  void writeSatellite(const ObservationEpoch& epoch, const SatelliteObservation& sat);
  void flushBuffer();

  std::string path_, tmpPath_;
  RinexObsHeader header_;
  std::FILE* file_ = nullptr;
  bool headerWritten_ = false;
  std::string buf_;
  std::vector<std::string> types_[kNumSystems];  ///< the types written per system
  std::size_t epochsWritten_ = 0;
  std::size_t valuesDropped_ = 0;
};

}  // namespace gss::gnss
