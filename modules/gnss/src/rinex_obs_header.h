#pragma once
/** @file rinex_obs_header.h
 *  Header record parser of RINEX 2/3/4 observation files (internal to gss_gnss). Used for the
 *  header itself and for the header records that follow an event epoch (flags 2-5). */
#include <cstddef>
#include <string>
#include <vector>

#include "gss/gnss/error.h"
#include "gss/gnss/rinex_obs.h"

namespace gss::gnss::rinex {

/** Supported observation versions: 2.10, 2.11, 3.01-3.05, 4.00 (compared in hundredths). */
bool isSupportedObsVersion(double version);

/** Band digit of a BeiDou type read from a file of `version`, in today's (3.04+) convention:
 *  3.01 called B1I band 1, and so did writers of 3.02/3.03 files; B1C (band 1) exists from 3.04. */
char beidouBandOfVersion(char band, double version);

/** The RINEX 2 types of `header.rinex2ObsTypes` mapped to RINEX 3 for one system, aligned with the
 *  record fields ("" where a type has no RINEX 3 equivalent, e.g. "C2" for GLONASS). */
std::vector<std::string> rinex2TypesForSystem(const std::vector<std::string>& rinex2Types, GnssSystem sys);

class ObsHeaderParser {
 public:
  ObsHeaderParser(RinexObsHeader& header, WarningCounter& warnings, std::string fileName)
      : h_(header), warnings_(warnings), file_(std::move(fileName)) {}

  /** The first line, RINEX VERSION / TYPE; throws InputError for a file that is not a supported
   *  observation file. */
  void parseVersionLine(const std::string& line, std::size_t lineNo);
  /** One header line (kept verbatim in header.lines when `inHeader`); true at END OF HEADER. */
  bool parseLine(const std::string& line, std::size_t lineNo, bool inHeader = true);
  /** After END OF HEADER: checks completeness and derives defaults; throws InputError. */
  void finishHeader(std::size_t lineNo);
  /** After the records of a header event: checks that no continuation is left open. */
  void finishEvent();

 private:
  void record(const std::string& label, const std::string& line, std::size_t lineNo);
  void obsTypes3(const std::string& line, std::size_t lineNo);
  void obsTypes2(const std::string& line, std::size_t lineNo);
  void glonassSlots(const std::string& line, std::size_t lineNo);
  void phaseShift(const std::string& line, std::size_t lineNo);
  void timeOfFirstObs(const std::string& line, std::size_t lineNo);
  void checkNoOpenContinuation() const;
  void mapRinex2Types();
  double number(const std::string& line, std::size_t col, std::size_t width, const char* record, std::size_t lineNo,
                double blankValue = 0.0) const;
  int integer(const std::string& line, std::size_t col, std::size_t width, const char* record, std::size_t lineNo,
              int blankValue = 0) const;
  [[noreturn]] void fail(std::size_t lineNo, const std::string& problem) const;

  RinexObsHeader& h_;
  WarningCounter& warnings_;
  std::string file_;
  bool timeSystemGiven_ = false;
  // Open continuations: number of entries still expected, and the line that announced them.
  int obsTypesSys_ = -1;
  int obsTypesLeft_ = 0;
  int rinex2TypesLeft_ = 0;
  int phaseShiftSatsLeft_ = 0;
  std::size_t continuationLine_ = 0;
};

}  // namespace gss::gnss::rinex
