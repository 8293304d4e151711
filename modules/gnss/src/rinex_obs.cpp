/** @file rinex_obs.cpp
 *  RINEX 2/3/4 observation epochs. Decisions on doubtful input:
 *  - An epoch line that cannot be read (bad date, flag, count, clock) is an InputError: without it
 *    the records that follow cannot be delimited. So is a non-numeric field in a RINEX 2
 *    observation record (its lines carry no satellite name, a damaged line set cannot be trusted).
 *  - A RINEX 3/4 satellite record with a non-numeric field or a malformed satellite name is
 *    skipped with a counted warning: each such line names its own satellite, the rest is safe.
 *  - A RINEX 3/4 epoch with fewer satellite records than announced (the next '>' comes early) is
 *    delivered with what it has and counted; at end of file it is an InputError.
 *  - Flags 2-5 apply the header records that follow to header() and are not delivered. Flag 6
 *    (cycle-slip records) is delivered as an epoch with flag CycleSlipRecords; it is exempt from
 *    the "time tag after the previous epoch" rule and does not move that reference.
 *  - A signal with no value (all its C/L/D/S fields blank) is dropped; a satellite with no signal
 *    left is omitted. LLI comes from the phase field; SSI from the phase field, or from the code
 *    field when the signal has no phase value. */
#include "gss/gnss/rinex_obs.h"

#include <algorithm>

#include "rinex_obs_fields.h"
#include "rinex_obs_header.h"
#include "rinex_obs_layout.h"

namespace gss::gnss {

using rinex::Decimal;
using rinex::FieldStatus;

namespace {

constexpr int kMaxSatellitesPerEpoch = 200;
constexpr std::size_t kFieldStride = 16;  // F14.3 + LLI + SSI
constexpr std::size_t kValueWidth = 14;
constexpr int kRinex2SatsPerLine = 12;
constexpr int kRinex2FieldsPerLine = 5;
constexpr int kGlonassSlots = 33;  // PRN 1..32

enum class SatFieldStatus { Ok, UnknownSystem, Malformed };

/** "G05", "G 5", " 5" (RINEX 2 GPS); range-checked by SatId::valid(). */
SatFieldStatus parseSatField(const std::string& line, std::size_t col, SatId& sat) {
  const char s3[3] = {rinex::charAt(line, col), rinex::charAt(line, col + 1), rinex::charAt(line, col + 2)};
  GnssSystem sys;
  if (!systemFromLetter(s3[0], sys)) return SatFieldStatus::UnknownSystem;
  return SatId::parse(s3, sat) ? SatFieldStatus::Ok : SatFieldStatus::Malformed;
}

bool isBlankLine(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](char c) { return c == ' ' || c == '\t'; });
}

bool isDigitOrBlank(char c) { return c == ' ' || (c >= '0' && c <= '9'); }

/** The fields of an epoch line. */
struct EpochLine {
  bool hasTime = false;
  GpsTime time;
  int flag = 0;
  int count = 0;  ///< satellites, or header records for flags 2-5
  double clock_s = kNoValue;
};

}  // namespace

struct RinexObsReader::Impl {
  Impl(std::unique_ptr<LineReader> source, RinexObsHeader& h, WarningCounter& w)
      : src(std::move(source)), header(h), warnings(w), headerParser(h, w, src->fileName()) {}

  std::unique_ptr<LineReader> src;
  RinexObsHeader& header;
  WarningCounter& warnings;
  rinex::ObsHeaderParser headerParser;
  std::string line;
  bool pushedBack = false;
  std::array<rinex::ObsLayout, kNumSystems> layouts;
  std::size_t rinex2NumTypes = 0;
  std::array<int8_t, kGlonassSlots> glonassChannel{};
  std::array<bool, kGlonassSlots> glonassChannelKnown{};
  bool haveLastTime = false;
  GpsTime lastTime;
  struct ListedSat { SatId sat; bool use = false; };
  std::vector<ListedSat> listed;  // RINEX 2 satellite list of the current epoch (reused)

  const std::string& file() const { return src->fileName(); }
  std::size_t lineNo() const { return src->lineNumber(); }
  [[noreturn]] void fail(std::size_t at, const std::string& problem) const { throw InputError(file(), at, problem); }
  void warn(const char* kind) { warnings.add(kind, file() + ":" + std::to_string(lineNo())); }
  bool v3() const { return header.version >= 3.0; }

  bool readLine() {
    if (pushedBack) { pushedBack = false; return true; }
    return src->getLine(line);
  }

  void readHeader();
  void rebuildTables();
  /** Reads one epoch group into `epoch`; false at end of file. `deliver` is false for header events. */
  bool readEpoch(ObservationEpoch& epoch, bool& deliver);

  EpochLine parseEpochLine3() const;
  EpochLine parseEpochLine2() const;
  GpsTime epochTime(int year, int month, int day, int hour, int minute, const Decimal& sec) const;
  int epochInt(std::size_t col, std::size_t width, const char* what) const;
  void applyHeaderEvent(int numRecords, std::size_t epochLine);
  void readSatellites3(const EpochLine& e, std::size_t epochLine, ObservationEpoch& epoch);
  void readSatellites2(const EpochLine& e, std::size_t epochLine, ObservationEpoch& epoch);
  void readSatelliteList2(int count, std::size_t epochLine);
  std::size_t beginSatellite(const rinex::ObsLayout& layout, ObservationEpoch& epoch) const;
  void endSatellite(SatId sat, std::size_t first, ObservationEpoch& epoch) const;
  /** Decodes fields [0, numFields) of `fields` from `line` starting at `firstCol` into the
   *  signals at `sigs`. Returns the 0-based column of a bad field, or npos. */
  std::size_t decodeFields(std::size_t firstCol, const rinex::ObsField* fields, std::size_t numFields,
                           SignalObservation* sigs) const;
};

void RinexObsReader::Impl::readHeader() {
  if (!src->getLine(line)) fail(1, "empty file (no RINEX VERSION / TYPE line)");
  headerParser.parseVersionLine(line, lineNo());
  for (;;) {
    if (!src->getLine(line)) fail(lineNo(), "file ends before END OF HEADER");
    if (headerParser.parseLine(line, lineNo())) break;
  }
  headerParser.finishHeader(lineNo());
  rebuildTables();
}

void RinexObsReader::Impl::rebuildTables() {
  for (int s = 0; s < kNumSystems; ++s) {
    if (v3()) layouts[std::size_t(s)].build(header.obsTypes[std::size_t(s)]);
    else layouts[std::size_t(s)].build(rinex::rinex2TypesForSystem(header.rinex2ObsTypes, GnssSystem(s)));
  }
  rinex2NumTypes = header.rinex2ObsTypes.size();
  glonassChannelKnown.fill(false);
  for (const auto& [sat, k] : header.glonassChannels) {
    if (sat.prn >= kGlonassSlots) continue;
    glonassChannel[sat.prn] = int8_t(k);
    glonassChannelKnown[sat.prn] = true;
  }
}

GpsTime RinexObsReader::Impl::epochTime(int year, int month, int day, int hour, int minute, const Decimal& sec) const {
  if (year < 1980 || year > 2200 || month < 1 || month > 12 || day < 1 || day > 31 || hour < 0 || hour > 23 ||
      minute < 0 || minute > 59 || sec.negative || sec.integerPart > 60)
    fail(lineNo(), "invalid epoch date/time");
  // Whole seconds go through the time-system conversion (BDT and leap-second offsets are whole
  // seconds); the fraction is added afterwards so that it stays exactly as written.
  const CalendarTime whole{year, month, day, hour, minute, double(sec.integerPart)};
  const GpsTime t = toGpst(whole, header.timeSystem);
  const double fraction = sec.numFractionDigits > 0 ? double(sec.fractionDigits) / rinex::kPow10[sec.numFractionDigits] : 0.0;
  return GpsTime::fromSeconds(t.wholeSeconds(), t.fraction() + fraction);
}

int RinexObsReader::Impl::epochInt(std::size_t col, std::size_t width, const char* what) const {
  int v = 0;
  const FieldStatus st = rinex::parseInt(line, col, width, v);
  if (st == FieldStatus::Bad)
    fail(lineNo(), std::string("epoch line: non-numeric ") + what + " at column " + std::to_string(col + 1) + ": " +
                       rinex::quoteField(line, col, width));
  return st == FieldStatus::Ok ? v : -1;
}

EpochLine RinexObsReader::Impl::parseEpochLine3() const {
  // '>', 1X, I4, 4(1X,I2.2), F11.7, 2X, I1, I3, 6X, F15.12
  EpochLine e;
  const char flag = rinex::charAt(line, 31);
  if (!isDigitOrBlank(flag) || flag > '6') fail(lineNo(), std::string("epoch line: invalid epoch flag '") + flag + "' at column 32");
  e.flag = flag == ' ' ? 0 : flag - '0';
  e.count = epochInt(32, 3, "number of satellites");
  if (e.count < 0 && rinex::trimmedField(line, 32, 3).empty()) e.count = 0;
  const int year = epochInt(2, 4, "year"), month = epochInt(7, 2, "month"), day = epochInt(10, 2, "day");
  const int hour = epochInt(13, 2, "hour"), minute = epochInt(16, 2, "minute");
  Decimal sec;
  const char* p;
  const std::size_t n = rinex::clipField(line, 18, 11, p);
  const FieldStatus st = n > 0 ? rinex::parseDecimal(p, n, sec) : FieldStatus::Blank;
  if (st == FieldStatus::Bad) fail(lineNo(), "epoch line: non-numeric seconds at column 19: " + rinex::quoteField(line, 18, 11));
  const bool allBlank = st == FieldStatus::Blank && rinex::trimmedField(line, 1, 17).empty();
  const bool isEvent = e.flag >= 2 && e.flag <= 5;
  if (!(allBlank && isEvent)) {  // events may leave the time blank
    if (st == FieldStatus::Blank) fail(lineNo(), "epoch line: missing seconds");
    e.time = epochTime(year, month, day, hour, minute, sec);
    e.hasTime = true;
  }
  if (rinex::parseDouble(line, 41, 15, e.clock_s) == FieldStatus::Bad)
    fail(lineNo(), "epoch line: non-numeric receiver clock offset at column 42: " + rinex::quoteField(line, 41, 15));
  return e;
}

EpochLine RinexObsReader::Impl::parseEpochLine2() const {
  // 1X, I2.2, 4(1X,I2), F11.7, 2X, I1, I3, 12(A1,I2), F12.9 (clock, first line only)
  EpochLine e;
  const char flag = rinex::charAt(line, 28);
  if (!isDigitOrBlank(flag) || flag > '6') fail(lineNo(), std::string("epoch line: invalid epoch flag '") + flag + "' at column 29");
  e.flag = flag == ' ' ? 0 : flag - '0';
  e.count = epochInt(29, 3, "number of satellites");
  if (e.count < 0 && rinex::trimmedField(line, 29, 3).empty()) e.count = 0;
  int yy = epochInt(0, 3, "year");
  const int month = epochInt(3, 3, "month"), day = epochInt(6, 3, "day");
  const int hour = epochInt(9, 3, "hour"), minute = epochInt(12, 3, "minute");
  Decimal sec;
  const char* p;
  const std::size_t n = rinex::clipField(line, 15, 11, p);
  const FieldStatus st = n > 0 ? rinex::parseDecimal(p, n, sec) : FieldStatus::Blank;
  if (st == FieldStatus::Bad) fail(lineNo(), "epoch line: non-numeric seconds at column 16: " + rinex::quoteField(line, 15, 11));
  const bool allBlank = st == FieldStatus::Blank && rinex::trimmedField(line, 0, 15).empty();
  const bool isEvent = e.flag >= 2 && e.flag <= 5;
  if (!(allBlank && isEvent)) {
    if (st == FieldStatus::Blank || yy < 0 || yy > 99) fail(lineNo(), "epoch line: missing or invalid date/time");
    yy += yy < 80 ? 2000 : 1900;  // RINEX 2 two-digit years: 80-99 -> 19xx, 00-79 -> 20xx
    e.time = epochTime(yy, month, day, hour, minute, sec);
    e.hasTime = true;
  }
  if (!isEvent && rinex::parseDouble(line, 68, 12, e.clock_s) == FieldStatus::Bad)
    fail(lineNo(), "epoch line: non-numeric receiver clock offset at column 69: " + rinex::quoteField(line, 68, 12));
  return e;
}

void RinexObsReader::Impl::applyHeaderEvent(int numRecords, std::size_t epochLine) {
  for (int i = 0; i < numRecords; ++i) {
    if (!readLine())
      fail(epochLine, "header event announces " + std::to_string(numRecords) + " records but the file ends after " + std::to_string(i));
    headerParser.parseLine(line, lineNo(), false);
  }
  headerParser.finishEvent();
  rebuildTables();
}

std::size_t RinexObsReader::Impl::beginSatellite(const rinex::ObsLayout& layout, ObservationEpoch& epoch) const {
  const std::size_t first = epoch.signals.size();
  if (first + layout.codes().size() > 0xFFFF) fail(lineNo(), "too many signals in one epoch");
  for (SignalCode c : layout.codes()) {
    epoch.signals.emplace_back();
    epoch.signals.back().code = c;
  }
  return first;
}

void RinexObsReader::Impl::endSatellite(SatId sat, std::size_t first, ObservationEpoch& epoch) const {
  auto& sigs = epoch.signals;
  std::size_t kept = first;
  for (std::size_t r = first; r < sigs.size(); ++r) {
    const SignalObservation& o = sigs[r];
    if (hasValue(o.pseudorange_m) || hasValue(o.carrierPhase_cyc) || hasValue(o.doppler_Hz) || hasValue(o.cn0_dBHz)) {
      if (kept != r) sigs[kept] = o;
      ++kept;
    }
  }
  sigs.resize(kept);
  if (kept == first) return;  // every value blank: satellite omitted
  SatelliteObservation s;
  s.sat = sat;
  s.firstSignal = uint16_t(first);
  s.numSignals = uint16_t(kept - first);
  if (sat.sys == GnssSystem::GLONASS && sat.prn < kGlonassSlots && glonassChannelKnown[sat.prn]) {
    s.glonassChannel = glonassChannel[sat.prn];
    s.glonassChannelKnown = true;
  }
  epoch.satellites.push_back(s);
}

std::size_t RinexObsReader::Impl::decodeFields(std::size_t firstCol, const rinex::ObsField* fields, std::size_t numFields,
                                               SignalObservation* sigs) const {
  const char* data = line.data();
  const std::size_t len = line.size();
  for (std::size_t i = 0; i < numFields; ++i) {
    const std::size_t col = firstCol + kFieldStride * i;
    if (col >= len) break;  // the rest of the record is blank
    const rinex::ObsField f = fields[i];
    if (f.signal < 0) continue;
    Decimal d;
    const FieldStatus st = rinex::parseDecimal(data + col, std::min(kValueWidth, len - col), d);
    if (st == FieldStatus::Blank) continue;
    if (st == FieldStatus::Bad) return col;
    const char lliChar = col + 14 < len ? data[col + 14] : ' ';
    const char ssiChar = col + 15 < len ? data[col + 15] : ' ';
    if (!isDigitOrBlank(lliChar)) return col + 14;
    if (!isDigitOrBlank(ssiChar)) return col + 15;
    const uint8_t lli = lliChar == ' ' ? 0 : uint8_t(lliChar - '0');
    const uint8_t ssi = ssiChar == ' ' ? 0 : uint8_t(ssiChar - '0');
    const double v = rinex::decimalValue(d);
    SignalObservation& o = sigs[f.signal];
    switch (f.kind) {
      case ObsKind::Code:
        o.pseudorange_m = v;
        if (!hasValue(o.carrierPhase_cyc)) o.ssi = ssi;
        break;
      case ObsKind::Phase:
        o.carrierPhase_cyc = v;
        o.lli = lli;
        o.ssi = ssi;
        break;
      case ObsKind::Doppler: o.doppler_Hz = v; break;
      case ObsKind::Strength: o.cn0_dBHz = v; break;
      default: break;
    }
  }
  return std::string::npos;
}

void RinexObsReader::Impl::readSatellites3(const EpochLine& e, std::size_t epochLine, ObservationEpoch& epoch) {
  for (int i = 0; i < e.count; ++i) {
    if (!readLine())
      fail(epochLine, "epoch announces " + std::to_string(e.count) + " satellites but the file ends after " + std::to_string(i));
    if (!line.empty() && line[0] == '>') {
      warn("epoch with fewer satellite records than announced");
      pushedBack = true;
      return;
    }
    SatId sat;
    switch (parseSatField(line, 0, sat)) {
      case SatFieldStatus::UnknownSystem: warn("satellite of an unknown system (skipped)"); continue;
      case SatFieldStatus::Malformed: warn("malformed satellite name (record skipped)"); continue;
      case SatFieldStatus::Ok: break;
    }
    if (!isPositioningSystem(sat.sys)) continue;  // SBAS, IRNSS: parsed and skipped
    const rinex::ObsLayout& layout = layouts[std::size_t(sat.sys)];
    if (layout.empty()) {
      warn("satellite of a system without observation types (skipped)");
      continue;
    }
    const std::size_t first = beginSatellite(layout, epoch);
    const std::size_t bad = decodeFields(3, layout.fields().data(), layout.fields().size(), epoch.signals.data() + first);
    if (bad != std::string::npos) {
      warnings.add("unreadable observation field (satellite record skipped)",
                   file() + ":" + std::to_string(lineNo()) + " column " + std::to_string(bad + 1));
      epoch.signals.resize(first);
      continue;
    }
    endSatellite(sat, first, epoch);
  }
}

void RinexObsReader::Impl::readSatelliteList2(int count, std::size_t epochLine) {
  listed.resize(std::size_t(count));
  for (int k = 0; k < count; ++k) {
    if (k > 0 && k % kRinex2SatsPerLine == 0 && !readLine())
      fail(epochLine, "epoch satellite list continues past the end of the file");
    const std::size_t col = std::size_t(32 + 3 * (k % kRinex2SatsPerLine));
    ListedSat& ls = listed[std::size_t(k)];
    ls.use = false;
    switch (parseSatField(line, col, ls.sat)) {
      case SatFieldStatus::UnknownSystem: warn("satellite of an unknown system (skipped)"); break;
      case SatFieldStatus::Malformed:
        fail(lineNo(), "epoch line: malformed satellite at column " + std::to_string(col + 1) + ": " + rinex::quoteField(line, col, 3));
      case SatFieldStatus::Ok: ls.use = isPositioningSystem(ls.sat.sys); break;
    }
  }
}

void RinexObsReader::Impl::readSatellites2(const EpochLine& e, std::size_t epochLine, ObservationEpoch& epoch) {
  readSatelliteList2(e.count, epochLine);
  const std::size_t linesPerSat = (rinex2NumTypes + kRinex2FieldsPerLine - 1) / kRinex2FieldsPerLine;
  for (int i = 0; i < e.count; ++i) {
    const ListedSat ls = listed[std::size_t(i)];
    const rinex::ObsLayout& layout = layouts[std::size_t(ls.sat.sys)];
    const bool use = ls.use && !layout.empty();
    const std::size_t first = use ? beginSatellite(layout, epoch) : 0;
    for (std::size_t j = 0; j < linesPerSat; ++j) {
      if (!readLine())
        fail(epochLine, "epoch announces " + std::to_string(e.count) + " satellites but the file ends in the records of satellite " +
                            std::to_string(i + 1));
      if (!use) continue;
      const std::size_t f0 = j * kRinex2FieldsPerLine;
      const std::size_t nf = std::min<std::size_t>(kRinex2FieldsPerLine, layout.fields().size() - f0);
      const std::size_t bad = decodeFields(0, layout.fields().data() + f0, nf, epoch.signals.data() + first);
      if (bad != std::string::npos)
        fail(lineNo(), "non-numeric observation field at column " + std::to_string(bad + 1) + ": " +
                           rinex::quoteField(line, bad, bad % kFieldStride < kValueWidth ? kValueWidth : 1));
    }
    if (use) endSatellite(ls.sat, first, epoch);
  }
}

bool RinexObsReader::Impl::readEpoch(ObservationEpoch& epoch, bool& deliver) {
  deliver = false;
  do {
    if (!readLine()) return false;
  } while (isBlankLine(line));
  const std::size_t epochLine = lineNo();
  if (v3() && line[0] != '>') {
    warn("unexpected line between epochs (skipped)");
    return true;
  }
  const EpochLine e = v3() ? parseEpochLine3() : parseEpochLine2();
  if (e.count < 0) fail(epochLine, "epoch line: negative count");
  if (e.flag >= 2 && e.flag <= 5) {
    applyHeaderEvent(e.count, epochLine);
    return true;
  }
  if (e.count > kMaxSatellitesPerEpoch)
    fail(epochLine, "epoch line: " + std::to_string(e.count) + " satellites (more than " + std::to_string(kMaxSatellitesPerEpoch) + ")");
  epoch.clear();
  epoch.time = e.time;
  epoch.flag = EpochFlag(e.flag);
  epoch.receiverClockOffset_s = e.clock_s;
  if (v3()) readSatellites3(e, epochLine, epoch);
  else readSatellites2(e, epochLine, epoch);
  if (epoch.flag != EpochFlag::CycleSlipRecords) {
    if (haveLastTime && epoch.time <= lastTime) {
      warnings.add("epoch not after the previous one (skipped)", file() + ":" + std::to_string(epochLine) + " " + epoch.time.toString(7));
      return true;
    }
    lastTime = epoch.time;
    haveLastTime = true;
  }
  deliver = true;
  return true;
}

RinexObsReader::RinexObsReader(const std::string& path) : RinexObsReader(openRinexText(path)) {}

RinexObsReader::RinexObsReader(std::unique_ptr<LineReader> source)
    : impl_(std::make_unique<Impl>(std::move(source), header_, warnings_)) {
  impl_->readHeader();
}

RinexObsReader::~RinexObsReader() = default;

const std::string& RinexObsReader::fileName() const { return impl_->file(); }

bool RinexObsReader::next(ObservationEpoch& epoch) {
  bool deliver = false;
  while (impl_->readEpoch(epoch, deliver)) {
    if (deliver) {
      ++epochsRead_;
      return true;
    }
  }
  return false;
}

}  // namespace gss::gnss
