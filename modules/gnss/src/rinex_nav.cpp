// RINEX 2.x / 3.0x / 4.00 navigation reader (RINEX 2.11, 3.05 and 4.00 format descriptions).
#include "gss/gnss/rinex_nav.h"

#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "gss/gnss/orbit.h"
#include "gss/gnss/time.h"

namespace gss::gnss {

namespace {

constexpr std::size_t kLabelColumn = 60;
constexpr std::size_t kFieldWidth = 19;
constexpr std::size_t kMaxRecordLines = 12;  // longest RINEX 4 record (CNV2) has 10 lines
constexpr double kWeek_s = kSecondsPerWeek;

// ---- fixed-column fields ------------------------------------------------------------------------

/** Substring [col, col+width) clipped to the line, without surrounding blanks. */
std::string trimmedField(const std::string& line, std::size_t col, std::size_t width) {
  if (col >= line.size()) return {};
  std::size_t b = col, e = std::min(line.size(), col + width);
  while (b < e && line[b] == ' ') ++b;
  while (e > b && line[e - 1] == ' ') --e;
  return line.substr(b, e - b);
}

bool isBlankText(const std::string& s, std::size_t from = 0, std::size_t width = std::string::npos) {
  const std::size_t end = width == std::string::npos ? s.size() : std::min(s.size(), from + width);
  for (std::size_t i = from; i < end; ++i)
    if (s[i] != ' ') return false;
  return true;
}

enum class FieldStatus { Ok, Blank, Bad };

/** A Fortran-style real ("-1.23D-04", " .5E+01"); blank (or past the end of a short line) -> Blank. */
FieldStatus parseReal(const std::string& line, std::size_t col, std::size_t width, double& out) {
  const std::string f = trimmedField(line, col, width);
  if (f.empty()) return FieldStatus::Blank;
  char buf[32];
  if (f.size() >= sizeof buf) return FieldStatus::Bad;
  for (std::size_t i = 0; i < f.size(); ++i) {
    char c = f[i];
    if (c == 'D' || c == 'd') c = 'E';
    if (!std::isdigit(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.' && c != 'E' && c != 'e')
      return FieldStatus::Bad;
    buf[i] = c;
  }
  buf[f.size()] = '\0';
  char* end = nullptr;
  const double v = std::strtod(buf, &end);
  if (end != buf + f.size() || !std::isfinite(v)) return FieldStatus::Bad;
  out = v;
  return FieldStatus::Ok;
}

FieldStatus parseInteger(const std::string& line, std::size_t col, std::size_t width, int& out) {
  const std::string f = trimmedField(line, col, width);
  if (f.empty()) return FieldStatus::Blank;
  std::size_t i = (f[0] == '-' || f[0] == '+') ? 1 : 0;
  if (i == f.size() || f.size() - i > 9) return FieldStatus::Bad;
  long v = 0;
  for (; i < f.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(f[i]))) return FieldStatus::Bad;
    v = v * 10 + (f[i] - '0');
  }
  out = int(f[0] == '-' ? -v : v);
  return FieldStatus::Ok;
}

/** A real that holds an integer flag/word; values outside int range map to `fallback` (no UB). */
int toInt(double v, int fallback = 0) {
  if (!std::isfinite(v) || std::fabs(v) > 2.0e9) return fallback;
  return int(std::lround(v));
}

/** The instant nearest to `ref` whose time of week (in a system time offset from GPST by
 *  `systemMinusGpst_s` whole-week aligned, e.g. BDT -14 s) equals tow_s. Handles toe/transmission
 *  times in the week before or after toc, and negative transmission times (RINEX 3 8.3). */
GpsTime nearestWithTow(const GpsTime& ref, double tow_s, double systemMinusGpst_s) {
  const GpsTime refSys = ref + systemMinusGpst_s;
  GpsTime t = refSys + (tow_s - refSys.tow_s());
  const double d = t - refSys;
  if (d > kWeek_s / 2) t -= kWeek_s * std::ceil((d - kWeek_s / 2) / kWeek_s);
  else if (d < -kWeek_s / 2) t += kWeek_s * std::ceil((-d - kWeek_s / 2) / kWeek_s);
  return t - systemMinusGpst_s;
}

// ---- the parser -----------------------------------------------------------------------------------

struct TextLine {
  std::string text;
  std::size_t number = 0;
};

enum IonoPart : unsigned { kGpsA = 1, kGpsB = 2, kBdsA = 4, kBdsB = 8, kQzsA = 16, kQzsB = 32, kGal = 64 };

class NavParser {
 public:
  NavParser(LineReader& reader, NavigationData& nav) : reader_(reader), nav_(nav), file_(reader.fileName()) {}
  void run();

 private:
  // line source with one line of lookahead
  bool nextLine(TextLine& out);
  const TextLine* peekLine();

  [[noreturn]] void fail(std::size_t lineNo, const std::string& problem) const { throw InputError(file_, lineNo, problem); }
  void warn(const std::string& kind, std::size_t lineNo, const std::string& detail = {}) {
    nav_.warnings.add(kind, file_ + ":" + std::to_string(lineNo) + (detail.empty() ? "" : ": " + detail));
  }
  double real(const TextLine& l, std::size_t col, std::size_t width) const;
  int integer(const TextLine& l, std::size_t col, std::size_t width, const char* what) const;

  // header
  void parseHeader();
  void parseVersionLine(const TextLine& l);
  void parseHeaderLine(const TextLine& l, const std::string& label);
  void parseIonosphericCorr(const TextLine& l);
  void parseRinex2Iono(const TextLine& l, bool alpha);
  void parseTimeSystemCorr(const TextLine& l);
  void parseDeltaUtc(const TextLine& l);

  // body
  void parseBody23();
  void parseBody4();
  bool isContinuation(const TextLine& l, bool needMore) const;
  void collectContinuation(std::size_t dataLines);
  bool recordSatellite(const TextLine& first, SatId& sat) const;
  void decodeEphemeris(SatId sat, NavMessage message);
  void decodeEph4(const TextLine& head);
  void decodeIon4(const TextLine& head);
  void decodeSto4(const TextLine& head);

  CalendarTime epochOf(const TextLine& l) const;
  void flattenValues();
  void decodeKepler(SatId sat, NavMessage message);
  void decodeGlonass(SatId sat);
  GpsTime glonassFrameTime(const CalendarTime& tocUtc, double tk_s) const;
  void mergeIono();

  std::size_t firstFieldColumn() const { return major_ == 2 ? 22 : 23; }
  std::size_t continuationColumn() const { return major_ == 2 ? 3 : 4; }

  LineReader& reader_;
  NavigationData& nav_;
  const std::string file_;
  int major_ = 0;
  GnssSystem rinex2System_ = GnssSystem::GPS;
  IonoParameters iono_;
  unsigned ionoParts_ = 0;
  TextLine pending_;
  bool hasPending_ = false, eof_ = false;
  std::vector<TextLine> record_;    // record_[0]: epoch line, then the data lines
  std::array<double, 48> values_{};  // record fields in RINEX order (3 on the epoch line, 4 per line)
};

bool NavParser::nextLine(TextLine& out) {
  if (hasPending_) {
    out = std::move(pending_);
    hasPending_ = false;
    return true;
  }
  if (eof_ || !reader_.getLine(out.text)) {
    eof_ = true;
    return false;
  }
  out.number = reader_.lineNumber();
  return true;
}

const TextLine* NavParser::peekLine() {
  if (!hasPending_) {
    if (eof_ || !reader_.getLine(pending_.text)) {
      eof_ = true;
      return nullptr;
    }
    pending_.number = reader_.lineNumber();
    hasPending_ = true;
  }
  return &pending_;
}

double NavParser::real(const TextLine& l, std::size_t col, std::size_t width) const {
  double v = 0.0;  // blank and missing trailing fields read as 0
  if (parseReal(l.text, col, width, v) == FieldStatus::Bad)
    fail(l.number, "non-numeric field '" + trimmedField(l.text, col, width) + "' at column " + std::to_string(col + 1));
  return v;
}

int NavParser::integer(const TextLine& l, std::size_t col, std::size_t width, const char* what) const {
  int v = 0;
  const FieldStatus s = parseInteger(l.text, col, width, v);
  if (s == FieldStatus::Bad)
    fail(l.number, std::string("non-integer ") + what + " '" + trimmedField(l.text, col, width) + "' at column " +
                       std::to_string(col + 1));
  if (s == FieldStatus::Blank) fail(l.number, std::string("missing ") + what + " at column " + std::to_string(col + 1));
  return v;
}

void NavParser::run() {
  parseHeader();
  if (major_ == 4) parseBody4();
  else parseBody23();
  mergeIono();
}

// ---- header -------------------------------------------------------------------------------------

void NavParser::parseHeader() {
  TextLine l;
  if (!nextLine(l)) fail(0, "empty file (no RINEX header)");
  parseVersionLine(l);
  while (nextLine(l)) {
    const std::string label = trimmedField(l.text, kLabelColumn, 20);
    if (label == "END OF HEADER") return;
    parseHeaderLine(l, label);
  }
  fail(reader_.lineNumber(), "missing END OF HEADER");
}

void NavParser::parseVersionLine(const TextLine& l) {
  if (trimmedField(l.text, kLabelColumn, 20) != "RINEX VERSION / TYPE")
    fail(l.number, "not a RINEX file (first line is not RINEX VERSION / TYPE)");
  double v = 0.0;
  if (parseReal(l.text, 0, 9, v) != FieldStatus::Ok) fail(l.number, "unreadable RINEX version '" + trimmedField(l.text, 0, 9) + "'");
  major_ = int(std::floor(v));
  if (major_ < 2 || major_ > 4) fail(l.number, "unsupported RINEX version " + trimmedField(l.text, 0, 9));
  const char type = l.text.size() > 20 ? l.text[20] : ' ';
  if (type == 'O') fail(l.number, "observation file given where a navigation file is expected");
  if (type == 'M') fail(l.number, "meteorological file given where a navigation file is expected");
  switch (type) {
    case 'N': rinex2System_ = GnssSystem::GPS; break;
    case 'G': rinex2System_ = GnssSystem::GLONASS; break;
    case 'H': rinex2System_ = GnssSystem::SBAS; break;
    case 'E':
    case 'L': rinex2System_ = GnssSystem::Galileo; break;
    default: fail(l.number, std::string("not a navigation file (file type '") + type + "')");
  }
}

void NavParser::parseHeaderLine(const TextLine& l, const std::string& label) {
  if (label == "IONOSPHERIC CORR") parseIonosphericCorr(l);
  else if (label == "ION ALPHA") parseRinex2Iono(l, true);
  else if (label == "ION BETA") parseRinex2Iono(l, false);
  else if (label == "TIME SYSTEM CORR") parseTimeSystemCorr(l);
  else if (label == "DELTA-UTC: A0,A1,T,W") parseDeltaUtc(l);
  else if (label == "LEAP SECONDS") {
    const int leap = integer(l, 0, 6, "leap seconds");
    if (nav_.leapSeconds < 0) nav_.leapSeconds = leap;
  }
  // Other labels (PGM / RUN BY / DATE, COMMENT, CORR TO SYSTEM TIME, MERGED FILE, DOI, ...) carry
  // nothing the positioning needs.
}

void NavParser::parseIonosphericCorr(const TextLine& l) {
  // RINEX 3: A4,1X,4D12.4 (GAL: three coefficients ai0..ai2).
  const std::string type = trimmedField(l.text, 0, 4);
  std::array<double, 4> c{};
  for (std::size_t k = 0; k < 4; ++k) c[k] = real(l, 5 + 12 * k, 12);
  if (type == "GPSA") { iono_.gpsAlpha = c; ionoParts_ |= kGpsA; }
  else if (type == "GPSB") { iono_.gpsBeta = c; ionoParts_ |= kGpsB; }
  else if (type == "BDSA") { iono_.bdsAlpha = c; ionoParts_ |= kBdsA; }
  else if (type == "BDSB") { iono_.bdsBeta = c; ionoParts_ |= kBdsB; }
  else if (type == "QZSA") { iono_.qzsAlpha = c; ionoParts_ |= kQzsA; }
  else if (type == "QZSB") { iono_.qzsBeta = c; ionoParts_ |= kQzsB; }
  else if (type == "GAL") { iono_.galileoAi = {c[0], c[1], c[2]}; ionoParts_ |= kGal; }
  else warn("nav header: unused IONOSPHERIC CORR type", l.number, type);
}

void NavParser::parseRinex2Iono(const TextLine& l, bool alpha) {
  std::array<double, 4> c{};  // RINEX 2: 2X,4D12.4
  for (std::size_t k = 0; k < 4; ++k) c[k] = real(l, 2 + 12 * k, 12);
  if (alpha) { iono_.gpsAlpha = c; ionoParts_ |= kGpsA; }
  else { iono_.gpsBeta = c; ionoParts_ |= kGpsB; }
}

void NavParser::parseTimeSystemCorr(const TextLine& l) {
  // RINEX 3: A4,1X,D17.10,D16.9,1X,I6,1X,I4
  TimeSystemCorrection c;
  c.type = trimmedField(l.text, 0, 4);
  c.a0_s = real(l, 5, 17);
  c.a1_sps = real(l, 22, 16);
  c.refTow_s = real(l, 38, 7);
  c.refWeek = toInt(real(l, 45, 5));
  nav_.timeCorrections.push_back(c);
}

void NavParser::parseDeltaUtc(const TextLine& l) {
  // RINEX 2: 3X,2D19.12,2I9
  TimeSystemCorrection c;
  c.type = "GPUT";
  c.a0_s = real(l, 3, 19);
  c.a1_sps = real(l, 22, 19);
  c.refTow_s = real(l, 41, 9);
  c.refWeek = toInt(real(l, 50, 9));
  nav_.timeCorrections.push_back(c);
}

void NavParser::mergeIono() {
  IonoParameters& out = nav_.iono;
  const auto both = [this](unsigned a, unsigned b) { return (ionoParts_ & a) && (ionoParts_ & b); };
  if (!out.hasGpsKlobuchar && both(kGpsA, kGpsB)) {
    out.hasGpsKlobuchar = true;
    out.gpsAlpha = iono_.gpsAlpha;
    out.gpsBeta = iono_.gpsBeta;
  }
  if (!out.hasBeidouKlobuchar && both(kBdsA, kBdsB)) {
    out.hasBeidouKlobuchar = true;
    out.bdsAlpha = iono_.bdsAlpha;
    out.bdsBeta = iono_.bdsBeta;
  }
  if (!out.hasQzssKlobuchar && both(kQzsA, kQzsB)) {
    out.hasQzssKlobuchar = true;
    out.qzsAlpha = iono_.qzsAlpha;
    out.qzsBeta = iono_.qzsBeta;
  }
  if (!out.hasGalileoNequick && (ionoParts_ & kGal)) {
    out.hasGalileoNequick = true;
    out.galileoAi = iono_.galileoAi;
  }
}

// ---- body, RINEX 2 and 3 --------------------------------------------------------------------------

/** Data lines of a record begin with blanks (RINEX 2: 3X, RINEX 3: 4X); a record's first line does
 *  not (system letter, or the RINEX 2 PRN in columns 1-2). An all-blank line counts only while the
 *  record still lacks lines (a line of spare fields). */
bool NavParser::isContinuation(const TextLine& l, bool needMore) const {
  if (isBlankText(l.text)) return needMore;
  return isBlankText(l.text, 0, 3);
}

void NavParser::collectContinuation(std::size_t dataLines) {
  while (const TextLine* next = peekLine()) {
    if (!isContinuation(*next, record_.size() <= dataLines)) break;
    if (record_.size() >= kMaxRecordLines) fail(next->number, "navigation record longer than " + std::to_string(kMaxRecordLines) + " lines");
    record_.emplace_back();
    nextLine(record_.back());
  }
}

/** Number of data lines after the epoch line (RINEX 3 A-tables; GLONASS 3.05+ adds a 4th). */
std::size_t dataLinesOf(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::GLONASS:
    case GnssSystem::SBAS: return 3;
    default: return 7;
  }
}

bool NavParser::recordSatellite(const TextLine& first, SatId& sat) const {
  const std::string& t = first.text;
  const auto at = [&t](std::size_t i) { return i < t.size() ? t[i] : ' '; };
  if (major_ == 2) {
    const char s3[3] = {systemLetter(rinex2System_), at(0), at(1)};
    return SatId::parse(s3, sat);
  }
  const char s3[3] = {at(0), at(1), at(2)};
  return SatId::parse(s3, sat);
}

void NavParser::parseBody23() {
  TextLine l;
  while (nextLine(l)) {
    if (isBlankText(l.text)) continue;
    GnssSystem sys = rinex2System_;
    if (major_ == 2) {
      if (isBlankText(l.text, 0, 2)) fail(l.number, "data line where a navigation record should start");
    } else if (l.text[0] == ' ') {
      fail(l.number, "data line where a navigation record should start");
    } else if (!systemFromLetter(l.text[0], sys)) {
      fail(l.number, std::string("unknown satellite system '") + l.text[0] + "'");
    }
    record_.clear();
    record_.push_back(std::move(l));
    const std::size_t need = dataLinesOf(sys);
    collectContinuation(need);
    if (record_.size() < need + 1)
      fail(record_.back().number, std::string("truncated ") + systemName(sys) + " record: " +
                                      std::to_string(record_.size() - 1) + " of " + std::to_string(need) + " data lines");
    SatId sat;
    if (!recordSatellite(record_.front(), sat)) {
      warn("nav: record with invalid satellite number skipped", record_.front().number, trimmedField(record_.front().text, 0, 3));
      continue;
    }
    decodeEphemeris(sat, NavMessage::Unknown);
  }
}

void NavParser::decodeEphemeris(SatId sat, NavMessage message) {
  if (!isPositioningSystem(sat.sys)) {
    warn(std::string("nav: ") + systemName(sat.sys) + " record skipped", record_.front().number);
    return;
  }
  flattenValues();
  if (sat.sys == GnssSystem::GLONASS) decodeGlonass(sat);
  else decodeKepler(sat, message);
}

// ---- body, RINEX 4 ------------------------------------------------------------------------------

void NavParser::parseBody4() {
  TextLine head;
  while (nextLine(head)) {
    if (isBlankText(head.text)) continue;
    if (head.text[0] != '>') fail(head.number, "expected a RINEX 4 record line starting with '>'");
    record_.clear();
    while (const TextLine* next = peekLine()) {
      if (!next->text.empty() && next->text[0] == '>') break;
      TextLine l;
      nextLine(l);
      if (isBlankText(l.text)) continue;
      if (record_.size() >= kMaxRecordLines) fail(l.number, "navigation record longer than " + std::to_string(kMaxRecordLines) + " lines");
      record_.push_back(std::move(l));
    }
    const std::string type = trimmedField(head.text, 2, 3);
    if (type == "EPH") decodeEph4(head);
    else if (type == "ION") decodeIon4(head);
    else if (type == "STO") decodeSto4(head);
    else warn("nav: RINEX 4 " + (type.empty() ? std::string("?") : type) + " record skipped", head.number);
  }
}

/** RINEX 4 message name to our kind for the systems we position with; Unknown = skip. */
NavMessage messageOf4(GnssSystem sys, const std::string& msg) {
  switch (sys) {
    case GnssSystem::GPS:
    case GnssSystem::QZSS: return msg == "LNAV" ? NavMessage::LNAV : NavMessage::Unknown;
    case GnssSystem::Galileo: return msg == "INAV" ? NavMessage::INAV : msg == "FNAV" ? NavMessage::FNAV : NavMessage::Unknown;
    case GnssSystem::BeiDou: return msg == "D1" ? NavMessage::D1 : msg == "D2" ? NavMessage::D2 : NavMessage::Unknown;
    case GnssSystem::GLONASS: return msg == "FDMA" ? NavMessage::FDMA : NavMessage::Unknown;
    default: return NavMessage::Unknown;
  }
}

void NavParser::decodeEph4(const TextLine& head) {
  SatId sat;
  const char s3[3] = {head.text.size() > 6 ? head.text[6] : ' ', head.text.size() > 7 ? head.text[7] : ' ',
                      head.text.size() > 8 ? head.text[8] : ' '};
  const std::string msg = trimmedField(head.text, 10, 4);
  if (!SatId::parse(s3, sat)) {
    warn("nav: RINEX 4 record with invalid satellite skipped", head.number, trimmedField(head.text, 6, 3));
    return;
  }
  const NavMessage kind = messageOf4(sat.sys, msg);
  if (kind == NavMessage::Unknown) {
    warn(std::string("nav: RINEX 4 EPH ") + systemLetter(sat.sys) + " " + msg + " record skipped", head.number);
    return;
  }
  const std::size_t need = dataLinesOf(sat.sys);
  if (record_.size() < need + 1)
    fail(record_.empty() ? head.number : record_.back().number,
         "truncated RINEX 4 EPH " + sat.toString() + " " + msg + " record: " + std::to_string(record_.size()) + " of " +
             std::to_string(need + 1) + " lines");
  SatId lineSat;
  if (!recordSatellite(record_.front(), lineSat) || lineSat != sat)
    fail(record_.front().number, "satellite of the epoch line differs from the record line (" + sat.toString() + ")");
  decodeEphemeris(sat, kind);
}

void NavParser::decodeIon4(const TextLine& head) {
  const char letter = head.text.size() > 6 ? head.text[6] : ' ';
  const std::string msg = trimmedField(head.text, 10, 4);
  if (record_.empty()) fail(head.number, "truncated RINEX 4 ION record");
  flattenValues();
  const auto klobuchar = [this](std::array<double, 4>& a, std::array<double, 4>& b) {
    for (int k = 0; k < 4; ++k) a[k] = values_[k], b[k] = values_[4 + k];
  };
  if ((letter == 'G' || letter == 'J') && msg == "LNAV") {
    if (record_.size() < 3) fail(record_.back().number, "truncated RINEX 4 ION LNAV record");
    klobuchar(letter == 'G' ? iono_.gpsAlpha : iono_.qzsAlpha, letter == 'G' ? iono_.gpsBeta : iono_.qzsBeta);
    ionoParts_ |= letter == 'G' ? (kGpsA | kGpsB) : (kQzsA | kQzsB);
  } else if (letter == 'C' && msg == "D1D2") {
    if (record_.size() < 3) fail(record_.back().number, "truncated RINEX 4 ION D1D2 record");
    klobuchar(iono_.bdsAlpha, iono_.bdsBeta);
    ionoParts_ |= kBdsA | kBdsB;
  } else if (letter == 'E' && msg == "IFNV") {
    iono_.galileoAi = {values_[0], values_[1], values_[2]};
    ionoParts_ |= kGal;
  } else {
    warn(std::string("nav: RINEX 4 ION ") + letter + " " + msg + " record skipped", head.number);
  }
}

void NavParser::decodeSto4(const TextLine& head) {
  if (record_.size() < 2) fail(record_.empty() ? head.number : record_.back().number, "truncated RINEX 4 STO record");
  // line 1: 4X, epoch, 1X, time offset type (e.g. GPUT); line 2: 4X, t_tm, A0, A1, A2
  const CalendarTime epoch = epochOf(record_[0]);
  TimeSystemCorrection c;
  c.type = trimmedField(record_[0].text, 24, 18);
  const GpsTime ref = GpsTime::fromCalendar(epoch);
  c.refWeek = ref.week();
  c.refTow_s = ref.tow_s();
  c.a0_s = real(record_[1], 4 + kFieldWidth, kFieldWidth);
  c.a1_sps = real(record_[1], 4 + 2 * kFieldWidth, kFieldWidth);
  nav_.timeCorrections.push_back(c);
}

// ---- record fields ------------------------------------------------------------------------------

CalendarTime NavParser::epochOf(const TextLine& l) const {
  CalendarTime c;
  if (major_ == 2) {  // I2,1X,I2.2,1X,I2,1X,I2,1X,I2,1X,I2,F5.1
    const int yy = integer(l, 3, 2, "year");
    c.year = yy < 80 ? 2000 + yy : 1900 + yy;
    c.month = integer(l, 6, 2, "month");
    c.day = integer(l, 9, 2, "day");
    c.hour = integer(l, 12, 2, "hour");
    c.minute = integer(l, 15, 2, "minute");
    c.second = real(l, 17, 5);
  } else {  // A1,I2.2,1X,I4,5(1X,I2.2)
    c.year = integer(l, 4, 4, "year");
    c.month = integer(l, 9, 2, "month");
    c.day = integer(l, 12, 2, "day");
    c.hour = integer(l, 15, 2, "hour");
    c.minute = integer(l, 18, 2, "minute");
    c.second = integer(l, 21, 2, "second");
  }
  if (c.year < 1980 || c.year > 2200 || c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.hour < 0 ||
      c.hour > 23 || c.minute < 0 || c.minute > 59 || c.second < 0 || c.second >= 61)
    fail(l.number, "invalid epoch in navigation record");
  return c;
}

void NavParser::flattenValues() {
  values_.fill(0.0);
  const TextLine& first = record_.front();
  for (std::size_t k = 0; k < 3; ++k) values_[k] = real(first, firstFieldColumn() + kFieldWidth * k, kFieldWidth);
  for (std::size_t i = 1; i < record_.size(); ++i)
    for (std::size_t k = 0; k < 4; ++k) {
      const std::size_t idx = 3 + 4 * (i - 1) + k;
      if (idx < values_.size()) values_[idx] = real(record_[i], continuationColumn() + kFieldWidth * k, kFieldWidth);
    }
}

/** Galileo: bit 9 of the data-source word = af0-af2/Toc/SISA for E5b,E1 (I/NAV); bit 8 = for
 *  E5a,E1 (F/NAV). Older writers set only the source bits (0 I/NAV E1-B, 1 F/NAV E5a-I, 2 I/NAV E5b-I). */
NavMessage galileoMessageFromSources(int sources) {
  if (sources & 0x200) return NavMessage::INAV;
  if (sources & 0x100) return NavMessage::FNAV;
  if ((sources & 0x2) && !(sources & 0x5)) return NavMessage::FNAV;
  return NavMessage::INAV;
}

void NavParser::decodeKepler(SatId sat, NavMessage message) {
  const auto& v = values_;
  const std::size_t lineNo = record_.front().number;
  KeplerEphemeris k;
  k.sat = sat;
  k.af0_s = v[0], k.af1_sps = v[1], k.af2_sps2 = v[2];
  k.iode = v[3], k.crs_m = v[4], k.deltaN_radps = v[5], k.m0_rad = v[6];
  k.cuc_rad = v[7], k.e = v[8], k.cus_rad = v[9], k.sqrtA_sqrtm = v[10];
  k.toeSow_s = v[11], k.cic_rad = v[12], k.omega0_rad = v[13], k.cis_rad = v[14];
  k.i0_rad = v[15], k.crc_m = v[16], k.omega_rad = v[17], k.omegaDot_radps = v[18];
  k.iDot_radps = v[19];
  k.accuracy_m = v[23] > 0 ? v[23] : 0.0;  // RINEX writes -1 for "no accuracy prediction"
  k.health = toInt(v[24], -1);
  k.tgd_s[0] = v[25];
  // Elements outside any GNSS orbit would give NaN or nonsense states: skip, do not fail.
  if (!(k.e >= 0.0 && k.e < 0.5) || !(k.sqrtA_sqrtm > 2000.0 && k.sqrtA_sqrtm < 8000.0) ||
      !(k.toeSow_s >= 0.0 && k.toeSow_s <= kWeek_s)) {
    warn("nav: record with implausible orbit elements skipped", lineNo, sat.toString());
    return;
  }
  const CalendarTime epoch = epochOf(record_.front());
  const bool bds = sat.sys == GnssSystem::BeiDou;
  const double sysMinusGpst = bds ? kBdtMinusGpst_s : 0.0;
  k.toc = bds ? toGpst(epoch, TimeSystem::BDT) : GpsTime::fromCalendar(epoch);
  k.toe = nearestWithTow(k.toc, k.toeSow_s, sysMinusGpst);  // week field ignored: toe is near toc
  // Transmission time: seconds of the week (may be negative); 0.9999e9 or nonsense = unknown.
  k.transmissionTime = std::fabs(v[27]) <= 2 * kWeek_s ? nearestWithTow(k.toc, v[27], sysMinusGpst) : k.toe;

  switch (sat.sys) {
    case GnssSystem::GPS:
      k.message = NavMessage::LNAV;
      k.dataSources = toInt(v[20]);  // codes on L2
      k.iodc = v[26];
      k.fitInterval_h = v[28] > 0 && v[28] < 1000 ? v[28] : 0.0;
      break;
    case GnssSystem::QZSS:
      k.message = NavMessage::LNAV;
      k.dataSources = toInt(v[20]);
      k.iodc = v[26];
      k.fitInterval_h = v[28] != 0 ? 4.0 : 2.0;  // RINEX 3 QZSS: fit-interval flag, 0 = 2 h
      break;
    case GnssSystem::Galileo:
      k.dataSources = toInt(v[20]);
      k.message = message != NavMessage::Unknown ? message : galileoMessageFromSources(k.dataSources);
      k.tgd_s[1] = v[26];
      break;
    case GnssSystem::BeiDou:
      k.message = message != NavMessage::Unknown ? message : (isBeidouGeo(sat) ? NavMessage::D2 : NavMessage::D1);
      k.tgd_s[1] = v[26];
      k.iodc = v[28];  // AODC
      break;
    default: return;
  }
  nav_.kepler.push_back(k);
}

GpsTime NavParser::glonassFrameTime(const CalendarTime& tocUtc, double tk_s) const {
  // RINEX 3: tk in seconds of the UTC week; some RINEX 2 writers give seconds of the UTC day.
  const GpsTime tocAsUtc = GpsTime::fromCalendar(tocUtc);  // UTC on the GPS-epoch grid
  const double leap = double(gpsMinusUtcAtUtc_s(tocUtc));
  if (!(std::fabs(tk_s) <= 2 * kWeek_s)) return tocAsUtc + leap;  // unknown (e.g. 0.999999999999E+09)
  GpsTime frame = nearestWithTow(tocAsUtc, tk_s, 0.0);
  if (std::fabs(frame - tocAsUtc) > 86400.0 && tk_s >= 0 && tk_s < 86400.0) {
    const double sod = double(tocUtc.hour) * 3600 + tocUtc.minute * 60 + tocUtc.second;
    frame = tocAsUtc + (tk_s - sod);
    if (frame - tocAsUtc > 43200.0) frame -= 86400.0;
    else if (frame - tocAsUtc < -43200.0) frame += 86400.0;
  }
  return frame + leap;
}

void NavParser::decodeGlonass(SatId sat) {
  const auto& v = values_;
  GlonassEphemeris g;
  g.sat = sat;
  g.tauN_s = v[0];
  g.gammaN = v[1];
  g.pos_m = Eigen::Vector3d(v[3], v[7], v[11]) * 1e3;
  g.vel_mps = Eigen::Vector3d(v[4], v[8], v[12]) * 1e3;
  g.acc_mps2 = Eigen::Vector3d(v[5], v[9], v[13]) * 1e3;
  g.health = toInt(v[6], -1);
  g.frequencyChannel = toInt(v[10], 99);
  g.ageOfOperation_days = toInt(v[14]);
  const double r = g.pos_m.norm();
  if (!(r > 1.5e7 && r < 4.0e7) || !(g.vel_mps.norm() < 1.0e4) || !(g.acc_mps2.norm() < 1.0e-2)) {
    warn("nav: GLONASS record with implausible state vector skipped", record_.front().number, sat.toString());
    return;
  }
  const CalendarTime epoch = epochOf(record_.front());  // UTC(SU)
  g.toe = utcToGpst(epoch);
  g.frameTime = glonassFrameTime(epoch, v[2]);
  nav_.glonass.push_back(g);
}

}  // namespace

void readRinexNav(LineReader& reader, NavigationData& into) { NavParser(reader, into).run(); }

void readRinexNav(const std::string& path, NavigationData& into) {
  const std::unique_ptr<LineReader> reader = openRinexText(path);
  readRinexNav(*reader, into);
}

NavigationData readRinexNav(const std::string& path) {
  NavigationData nav;
  readRinexNav(path, nav);
  return nav;
}

}  // namespace gss::gnss
