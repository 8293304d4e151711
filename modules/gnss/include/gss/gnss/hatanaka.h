#pragma once
/** @file hatanaka.h
 *  Hatanaka compact RINEX (CRINEX 1.0 for RINEX 2, CRINEX 3.0 for RINEX 3/4): a streaming decoder
 *  that turns compact lines back into RINEX observation lines, and the encoder behind
 *  `gssrtk convert --to crx`. Written from the format description (Hatanaka 2008, "A compression
 *  format and tools for GNSS observation data"). */
#include <iosfwd>
#include <memory>
#include <string>

#include "gss/gnss/line_reader.h"

namespace gss::gnss {

/** Decodes a compact RINEX stream to RINEX lines, one epoch at a time (memory: the previous epoch
 *  line and, per satellite of the previous epoch, its difference history and LLI/SSI flags).
 *  Output follows CRX2RNX's layout (trailing blanks dropped, RINEX 2 continuation lines rebuilt),
 *  except that numbers below 1 keep their leading zero ("0.123", where CRX2RNX writes ".123").
 *  Errors (InputError) name the compact file and its line; lineNumber() is the compact line the
 *  last returned RINEX line came from. */
class CrxDecoder final : public LineReader {
 public:
  explicit CrxDecoder(std::unique_ptr<LineReader> compactSource);
  ~CrxDecoder() override;
  bool getLine(std::string& line) override;
  std::size_t lineNumber() const override;
  const std::string& fileName() const override;

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/** Encodes RINEX observation lines into compact RINEX (CRINEX 1.0 for RINEX 2, 3.0 for RINEX 3
 *  and 4; difference order 3, as RNX2CRX), written to `out`. Observations must be F14.3 and clock
 *  offsets F12.9 (RINEX 2) / F15.12 (RINEX 3/4); trailing blanks of data lines are not kept. */
class CrxEncoder {
 public:
  /** `sourceName` is used in error messages. The CRINEX PROG / DATE line gets the current UTC
   *  time ("dd-Mon-yy HH:MM"), or `programDate` when given (reproducible output). */
  CrxEncoder(std::ostream& out, std::string sourceName);
  CrxEncoder(std::ostream& out, std::string sourceName, std::string programDate);
  ~CrxEncoder();
  /** Feed the RINEX file line by line (header included). Throws InputError on malformed input. */
  void putLine(const std::string& rinexLine);
  /** Flush; call once at the end. */
  void finish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/** Compresses the RINEX observation file `rinexPath` (plain or gzip) to `crxPath` (written to a
 *  temporary name, then renamed; gzip-compressed when `crxPath` ends in ".gz"). Throws InputError
 *  on bad input. */
void compressRinexFile(const std::string& rinexPath, const std::string& crxPath);
/** Decompresses `crxPath` (plain or gzip) to a RINEX observation file `rinexPath` (temp name,
 *  then rename; gzip when `rinexPath` ends in ".gz"). */
void decompressCrxFile(const std::string& crxPath, const std::string& rinexPath);

}  // namespace gss::gnss
