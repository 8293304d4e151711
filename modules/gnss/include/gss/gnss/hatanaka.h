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

/** Decodes a compact RINEX stream to RINEX lines. Errors name the compact file and its line. */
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

/** Encodes RINEX observation lines into compact RINEX, written to `out`. */
class CrxEncoder {
 public:
  /** `sourceName` is used in error messages. */
  CrxEncoder(std::ostream& out, std::string sourceName);
  ~CrxEncoder();
  /** Feed the RINEX file line by line (header included). Throws InputError on malformed input. */
  void putLine(const std::string& rinexLine);
  /** Flush; call once at the end. */
  void finish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/** Compresses the RINEX observation file `rinexPath` to `crxPath` (written to a temporary name,
 *  then renamed). Throws InputError on bad input. */
void compressRinexFile(const std::string& rinexPath, const std::string& crxPath);
/** Decompresses `crxPath` to a RINEX observation file `rinexPath` (temp name, then rename). */
void decompressCrxFile(const std::string& crxPath, const std::string& rinexPath);

}  // namespace gss::gnss
