#pragma once
/** @file epoch_source.h
 *  A stream of one receiver's observation epochs, whatever the file format: RinexObsReader
 *  implements it, and so does the CLI's reader of one station of a rawlog. Processing (SPP, the
 *  RTK measurement builder) reads through this interface only. */
#include <string>

#include "gss/gnss/error.h"
#include "gss/gnss/observation.h"

namespace gss::gnss {

struct RinexObsHeader;

class EpochSource {
 public:
  virtual ~EpochSource() = default;
  /** The station's header as valid for the epoch last returned by next() (header events applied). */
  virtual const RinexObsHeader& header() const = 0;
  /** Next epoch (flags 0, 1, 6) into `epoch`, reusing its storage; false at the end. Throws
   *  InputError on invalid content. */
  virtual bool next(ObservationEpoch& epoch) = 0;
  /** Skippable problems met so far. */
  virtual const WarningCounter& warnings() const = 0;
  /** The file read, for messages. */
  virtual const std::string& fileName() const = 0;
};

}  // namespace gss::gnss
