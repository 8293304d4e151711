#include "rinex_obs_header.h"

#include <cmath>

#include "rinex_obs_fields.h"

namespace gss::gnss::rinex {

namespace {
constexpr std::size_t kLabelColumn = 60;
constexpr std::size_t kMaxHeaderLines = 10000;  // bounds memory on a file without END OF HEADER
constexpr std::size_t kMaxComments = 10000;
constexpr int kMaxObsTypes = 999;

/** A three-character satellite field "G05"; false when blank or malformed. */
bool satField(const std::string& line, std::size_t col, SatId& sat) {
  const char s3[3] = {charAt(line, col), charAt(line, col + 1), charAt(line, col + 2)};
  return SatId::parse(s3, sat);
}

bool blank(const std::string& line, std::size_t col, std::size_t width) { return trimmedField(line, col, width).empty(); }

TimeSystem defaultTimeSystem(char satelliteSystem) {
  // RINEX 3 section 5.4: single-system files may omit the time system; it is then the system's own.
  switch (satelliteSystem) {
    case 'R': return TimeSystem::GLO;
    case 'E': return TimeSystem::GAL;
    case 'C': return TimeSystem::BDT;
    case 'J': return TimeSystem::QZS;
    case 'I': return TimeSystem::IRN;
    default: return TimeSystem::GPS;
  }
}
}  // namespace

bool isSupportedObsVersion(double version) {
  const long v = std::lround(version * 100.0);
  return v == 210 || v == 211 || (v >= 301 && v <= 305) || v == 400;
}

char beidouBandOfVersion(char band, double version) {
  if (version >= 3.0 && version < 3.035 && band == '1') return '2';
  return normaliseBeidouBand(band, version);
}

std::vector<std::string> rinex2TypesForSystem(const std::vector<std::string>& rinex2Types, GnssSystem sys) {
  std::vector<std::string> out;
  out.reserve(rinex2Types.size());
  for (const std::string& t : rinex2Types) out.push_back(rinex2ToRinex3Type(t, sys));
  return out;
}

void ObsHeaderParser::fail(std::size_t lineNo, const std::string& problem) const { throw InputError(file_, lineNo, problem); }

double ObsHeaderParser::number(const std::string& line, std::size_t col, std::size_t width, const char* rec,
                               std::size_t lineNo, double blankValue) const {
  double v = blankValue;
  if (parseDouble(line, col, width, v) == FieldStatus::Bad)
    fail(lineNo, std::string(rec) + ": non-numeric field at column " + std::to_string(col + 1) + ": " +
                     quoteField(line, col, width));
  return v;
}

int ObsHeaderParser::integer(const std::string& line, std::size_t col, std::size_t width, const char* rec,
                             std::size_t lineNo, int blankValue) const {
  int v = blankValue;
  if (parseInt(line, col, width, v) == FieldStatus::Bad)
    fail(lineNo, std::string(rec) + ": non-integer field at column " + std::to_string(col + 1) + ": " +
                     quoteField(line, col, width));
  return v;
}

void ObsHeaderParser::parseVersionLine(const std::string& line, std::size_t lineNo) {
  if (trimmedField(line, kLabelColumn, 20) != "RINEX VERSION / TYPE")
    fail(lineNo, "not a RINEX file (first line is not RINEX VERSION / TYPE)");
  h_.lines.push_back(line);
  const char type = charAt(line, 20);
  if (type != 'O') fail(lineNo, std::string("not an observation file (type ") + type + ")");
  double version = 0.0;
  if (parseDouble(line, 0, 9, version) != FieldStatus::Ok) fail(lineNo, "unreadable RINEX version " + quoteField(line, 0, 9));
  if (!isSupportedObsVersion(version))
    fail(lineNo, "unsupported RINEX observation version " + trimmedField(line, 0, 9) +
                     " (supported: 2.10, 2.11, 3.01-3.05, 4.00)");
  h_.version = version;
  char sys = charAt(line, 40);
  if (sys == ' ') sys = 'G';  // RINEX 2: blank means GPS
  GnssSystem s;
  if (sys != 'M' && !systemFromLetter(sys, s)) {
    warnings_.add("unknown satellite system in RINEX VERSION / TYPE (read as mixed)", file_ + ":" + std::to_string(lineNo));
    sys = 'M';
  }
  h_.satelliteSystem = sys;
}

bool ObsHeaderParser::parseLine(const std::string& line, std::size_t lineNo, bool inHeader) {
  if (inHeader) {
    if (h_.lines.size() >= kMaxHeaderLines) fail(lineNo, "header longer than " + std::to_string(kMaxHeaderLines) + " lines");
    h_.lines.push_back(line);
  }
  const std::string label = trimmedField(line, kLabelColumn, 20);
  if (label == "END OF HEADER") return true;
  record(label, line, lineNo);
  return false;
}

void ObsHeaderParser::record(const std::string& label, const std::string& line, std::size_t lineNo) {
  const bool v3 = h_.version >= 3.0;
  if (label == "SYS / # / OBS TYPES" && v3) return obsTypes3(line, lineNo);
  if (label == "# / TYPES OF OBSERV" && !v3) return obsTypes2(line, lineNo);
  if (label == "GLONASS SLOT / FRQ #") return glonassSlots(line, lineNo);
  if (label == "SYS / PHASE SHIFT" || label == "SYS / PHASE SHIFTS") return phaseShift(line, lineNo);
  if (label == "TIME OF FIRST OBS") return timeOfFirstObs(line, lineNo);
  if (label == "PGM / RUN BY / DATE") {
    h_.programName = textField(line, 0, 20);
    h_.runBy = textField(line, 20, 20);
    h_.date = textField(line, 40, 20);
  } else if (label == "MARKER NAME") {
    h_.markerName = textField(line, 0, 60);
  } else if (label == "MARKER NUMBER") {
    h_.markerNumber = textField(line, 0, 20);
  } else if (label == "MARKER TYPE") {
    h_.markerType = textField(line, 0, 20);
  } else if (label == "OBSERVER / AGENCY") {
    h_.observer = textField(line, 0, 20);
    h_.agency = textField(line, 20, 40);
  } else if (label == "REC # / TYPE / VERS") {
    h_.receiverNumber = textField(line, 0, 20);
    h_.receiverType = textField(line, 20, 20);
    h_.receiverVersion = textField(line, 40, 20);
  } else if (label == "ANT # / TYPE") {
    h_.antennaNumber = textField(line, 0, 20);
    h_.antennaType = textField(line, 20, 20);
  } else if (label == "APPROX POSITION XYZ") {
    for (int i = 0; i < 3; ++i) h_.approxPosition_m[i] = number(line, std::size_t(14 * i), 14, "APPROX POSITION XYZ", lineNo);
    h_.hasApproxPosition = !h_.approxPosition_m.isZero();  // (0,0,0) is the RINEX "unknown"
  } else if (label == "ANTENNA: DELTA H/E/N") {
    for (int i = 0; i < 3; ++i) h_.antennaDeltaHen_m[i] = number(line, std::size_t(14 * i), 14, "ANTENNA: DELTA H/E/N", lineNo);
  } else if (label == "INTERVAL") {
    h_.interval_s = number(line, 0, 10, "INTERVAL", lineNo);
    if (!(h_.interval_s >= 0.0)) fail(lineNo, "INTERVAL: negative interval " + quoteField(line, 0, 10));
  } else if (label == "LEAP SECONDS") {
    h_.leapSeconds = integer(line, 0, 6, "LEAP SECONDS", lineNo, -1);
  } else if (label == "SIGNAL STRENGTH UNIT") {
    h_.signalStrengthUnit = trimmedField(line, 0, 20);
  } else if (label == "COMMENT") {
    if (h_.comments.size() < kMaxComments) h_.comments.push_back(textField(line, 0, 60));
  }
  // Other records (TIME OF LAST OBS, # OF SATELLITES, WAVELENGTH FACT L1/2, GLONASS COD/PHS/BIS,
  // ANTENNA: DELTA X/Y/Z, ...) are not used in processing; they stay in header.lines.
}

void ObsHeaderParser::obsTypes3(const std::string& line, std::size_t lineNo) {
  // A1, 2X, I3, 13(1X,A3); continuation lines: 6X, 13(1X,A3).
  const char letter = charAt(line, 0);
  if (letter != ' ') {
    if (obsTypesLeft_ > 0) fail(continuationLine_, "SYS / # / OBS TYPES: " + std::to_string(obsTypesLeft_) + " types missing");
    GnssSystem sys;
    if (!systemFromLetter(letter, sys)) {
      warnings_.add("SYS / # / OBS TYPES of an unknown system (ignored)", file_ + ":" + std::to_string(lineNo));
      obsTypesSys_ = -1;
    } else {
      obsTypesSys_ = int(sys);
      h_.obsTypes[std::size_t(sys)].clear();
    }
    obsTypesLeft_ = integer(line, 3, 3, "SYS / # / OBS TYPES", lineNo);
    if (obsTypesLeft_ < 0 || obsTypesLeft_ > kMaxObsTypes) fail(lineNo, "SYS / # / OBS TYPES: invalid number of types");
    continuationLine_ = lineNo;
  } else if (obsTypesLeft_ == 0) {
    warnings_.add("SYS / # / OBS TYPES continuation without an open record (ignored)", file_ + ":" + std::to_string(lineNo));
    return;
  }
  for (int k = 0; k < 13 && obsTypesLeft_ > 0; ++k) {
    std::string t = trimmedField(line, std::size_t(7 + 4 * k), 3);
    if (t.empty()) break;
    --obsTypesLeft_;
    if (obsTypesSys_ < 0) continue;
    if (GnssSystem(obsTypesSys_) == GnssSystem::BeiDou && t.size() == 3) t[1] = beidouBandOfVersion(t[1], h_.version);
    h_.obsTypes[std::size_t(obsTypesSys_)].push_back(t);
  }
}

void ObsHeaderParser::obsTypes2(const std::string& line, std::size_t lineNo) {
  // I6, 9(4X,A2); continuation lines: 6X, 9(4X,A2).
  if (!blank(line, 0, 6)) {
    if (rinex2TypesLeft_ > 0) fail(continuationLine_, "# / TYPES OF OBSERV: " + std::to_string(rinex2TypesLeft_) + " types missing");
    rinex2TypesLeft_ = integer(line, 0, 6, "# / TYPES OF OBSERV", lineNo);
    if (rinex2TypesLeft_ <= 0 || rinex2TypesLeft_ > kMaxObsTypes) fail(lineNo, "# / TYPES OF OBSERV: invalid number of types");
    h_.rinex2ObsTypes.clear();
    continuationLine_ = lineNo;
  } else if (rinex2TypesLeft_ == 0) {
    warnings_.add("# / TYPES OF OBSERV continuation without an open record (ignored)", file_ + ":" + std::to_string(lineNo));
    return;
  }
  for (int k = 0; k < 9 && rinex2TypesLeft_ > 0; ++k) {
    const std::string t = trimmedField(line, std::size_t(10 + 6 * k), 2);
    if (t.empty()) break;
    --rinex2TypesLeft_;
    h_.rinex2ObsTypes.push_back(t);
  }
  if (rinex2TypesLeft_ == 0) mapRinex2Types();
}

void ObsHeaderParser::mapRinex2Types() {
  // One list serves every system of a RINEX 2 file; the RINEX 3 view names, per system, the types
  // that have an equivalent (duplicates such as GLONASS C1/P1 on one signal kept once).
  const GnssSystem single = [&] {
    GnssSystem s = GnssSystem::GPS;
    systemFromLetter(h_.satelliteSystem, s);
    return s;
  }();
  for (int i = 0; i < kNumSystems; ++i) {
    auto& list = h_.obsTypes[std::size_t(i)];
    list.clear();
    if (h_.satelliteSystem != 'M' && GnssSystem(i) != single) continue;
    for (const std::string& t : rinex2TypesForSystem(h_.rinex2ObsTypes, GnssSystem(i))) {
      bool dup = t.empty();
      for (const std::string& u : list) dup = dup || u == t;
      if (!dup) list.push_back(t);
    }
  }
}

void ObsHeaderParser::glonassSlots(const std::string& line, std::size_t lineNo) {
  // I3, 1X, 8(A3,1X,I2,1X); continuation lines: 4X, 8(A3,1X,I2,1X). The count is informative:
  // the entries present are read.
  for (int k = 0; k < 8; ++k) {
    const std::size_t col = std::size_t(4 + 7 * k);
    if (blank(line, col, 3)) break;
    SatId sat;
    if (!satField(line, col, sat) || sat.sys != GnssSystem::GLONASS) {
      warnings_.add("GLONASS SLOT / FRQ # entry not a GLONASS satellite (ignored)",
                    file_ + ":" + std::to_string(lineNo) + " " + quoteField(line, col, 3));
      continue;
    }
    const int k_ch = integer(line, col + 4, 2, "GLONASS SLOT / FRQ #", lineNo, 99);
    if (k_ch < -7 || k_ch > 13) {
      warnings_.add("GLONASS SLOT / FRQ # channel out of range (ignored)", file_ + ":" + std::to_string(lineNo));
      continue;
    }
    h_.glonassChannels[sat] = k_ch;
  }
}

void ObsHeaderParser::phaseShift(const std::string& line, std::size_t lineNo) {
  // A1, 1X, A3, 1X, F8.5, 2X, I2.2, 10(1X,A3); continuation lines: 18X, 10(1X,A3).
  const char letter = charAt(line, 0);
  if (letter != ' ') {
    if (phaseShiftSatsLeft_ > 0) fail(continuationLine_, "SYS / PHASE SHIFT: " + std::to_string(phaseShiftSatsLeft_) + " satellites missing");
    PhaseShift ps;
    if (!systemFromLetter(letter, ps.sys)) {
      warnings_.add("SYS / PHASE SHIFT of an unknown system (ignored)", file_ + ":" + std::to_string(lineNo));
      return;
    }
    ps.obsType = trimmedField(line, 2, 3);
    if (ps.sys == GnssSystem::BeiDou && ps.obsType.size() == 3) ps.obsType[1] = beidouBandOfVersion(ps.obsType[1], h_.version);
    ps.shift_cyc = number(line, 6, 8, "SYS / PHASE SHIFT", lineNo);
    phaseShiftSatsLeft_ = integer(line, 16, 2, "SYS / PHASE SHIFT", lineNo);
    if (phaseShiftSatsLeft_ < 0) fail(lineNo, "SYS / PHASE SHIFT: negative number of satellites");
    continuationLine_ = lineNo;
    h_.phaseShifts.push_back(std::move(ps));
  } else if (phaseShiftSatsLeft_ == 0 || h_.phaseShifts.empty()) {
    warnings_.add("SYS / PHASE SHIFT continuation without an open record (ignored)", file_ + ":" + std::to_string(lineNo));
    return;
  }
  PhaseShift& ps = h_.phaseShifts.back();
  for (int k = 0; k < 10 && phaseShiftSatsLeft_ > 0; ++k) {
    const std::size_t col = std::size_t(19 + 4 * k);
    if (blank(line, col, 3)) break;
    --phaseShiftSatsLeft_;
    SatId sat;
    if (!satField(line, col, sat)) fail(lineNo, "SYS / PHASE SHIFT: bad satellite at column " + std::to_string(col + 1) + ": " + quoteField(line, col, 3));
    ps.sats.push_back(sat);
  }
}

void ObsHeaderParser::timeOfFirstObs(const std::string& line, std::size_t lineNo) {
  // 5I6, F13.7, 5X, A3.
  const char* rec = "TIME OF FIRST OBS";
  CalendarTime c;
  c.year = integer(line, 0, 6, rec, lineNo, -1);
  c.month = integer(line, 6, 6, rec, lineNo, -1);
  c.day = integer(line, 12, 6, rec, lineNo, -1);
  c.hour = integer(line, 18, 6, rec, lineNo, -1);
  c.minute = integer(line, 24, 6, rec, lineNo, -1);
  c.second = number(line, 30, 13, rec, lineNo, -1.0);
  if (c.year < 1980 || c.year > 2200 || c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.hour < 0 ||
      c.hour > 23 || c.minute < 0 || c.minute > 59 || !(c.second >= 0.0 && c.second < 61.0))
    fail(lineNo, "TIME OF FIRST OBS: invalid date/time");
  h_.timeOfFirstObs = c;
  h_.hasTimeOfFirstObs = true;
  const std::string ts = trimmedField(line, 48, 3);
  timeSystemGiven_ = false;
  if (!ts.empty()) {
    if (parseTimeSystem(ts, h_.timeSystem)) timeSystemGiven_ = true;
    else warnings_.add("unknown time system in TIME OF FIRST OBS (default used)", file_ + ":" + std::to_string(lineNo) + " '" + ts + "'");
  }
}

void ObsHeaderParser::checkNoOpenContinuation() const {
  if (obsTypesLeft_ > 0) fail(continuationLine_, "SYS / # / OBS TYPES: " + std::to_string(obsTypesLeft_) + " types missing");
  if (rinex2TypesLeft_ > 0) fail(continuationLine_, "# / TYPES OF OBSERV: " + std::to_string(rinex2TypesLeft_) + " types missing");
  if (phaseShiftSatsLeft_ > 0) fail(continuationLine_, "SYS / PHASE SHIFT: " + std::to_string(phaseShiftSatsLeft_) + " satellites missing");
}

void ObsHeaderParser::finishHeader(std::size_t lineNo) {
  checkNoOpenContinuation();
  if (!timeSystemGiven_) h_.timeSystem = defaultTimeSystem(h_.satelliteSystem);
  bool anyTypes = false;
  for (const auto& list : h_.obsTypes) anyTypes = anyTypes || !list.empty();
  if (h_.version < 3.0 ? h_.rinex2ObsTypes.empty() : !anyTypes)
    fail(lineNo, h_.version < 3.0 ? "header has no # / TYPES OF OBSERV" : "header has no SYS / # / OBS TYPES");
}

void ObsHeaderParser::finishEvent() { checkNoOpenContinuation(); }

}  // namespace gss::gnss::rinex
