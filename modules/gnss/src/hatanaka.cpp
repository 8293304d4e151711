// Hatanaka compact RINEX (CRINEX 1.0 for RINEX 2, CRINEX 3.0 for RINEX 3/4), written from the
// format description (Hatanaka 2008, Bull. GSI 55; RNXCMP documentation). Summary of the format:
//  - two CRINEX header lines, then the RINEX header verbatim;
//  - per epoch: the epoch line (RINEX 2: with the satellite continuation lines joined and the clock
//    removed; RINEX 3: columns 1-41 followed by the satellite list) as a character difference
//    against the previous one (' ' = unchanged, '&' = becomes a space, other = new character);
//    a full line starts with '&' (CRINEX 1) or '>' (CRINEX 3) and restarts every arc;
//  - the receiver clock offset line (integer, differenced like a data field; empty when blank);
//  - one line per satellite: the fields (value x 1000, no decimal point) separated by one space,
//    "n&v" starting an arc of difference order n at value v, otherwise the n-th order difference,
//    an empty field for a blank observation; then a space and the LLI/SSI characters as a
//    character difference against the satellite's previous ones. Trailing blanks are dropped.
//  - event epochs (flag 2-5, and 6 in CRINEX 3) are full lines followed by their records verbatim;
//    the next epoch must be a full line. In CRINEX 3 a line starting with '&' where an epoch line
//    is expected is an escape (comment) line and is skipped.
#include "gss/gnss/hatanaka.h"

#include <zlib.h>

#include <array>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <streambuf>
#include <string_view>
#include <vector>

#include "gss/gnss/error.h"

namespace gss::gnss {

namespace {

constexpr int kMaxDiffOrder = 9;          // one digit before '&'; RNX2CRX writes 3
constexpr int kEncoderOrder = 3;          // difference order our encoder uses
constexpr int kMaxSatellites = 999;       // the I3 satellite count of the epoch line
constexpr int kMaxObsTypes = 100;         // per system (RINEX 2: per file)
constexpr int kMaxSpecialRecords = 999;   // the I3 record count of an event line
constexpr std::size_t kMaxCompactLine = 16384;
// RNX2CRX restarts an arc when a difference exceeds 1e6 (RINEX units), i.e. 1e9 in thousandths.
constexpr std::int64_t kRestartThreshold = 1000000000;
constexpr std::size_t kFlushBytes = 1 << 20;

bool hasLabel(const std::string& line, std::string_view label) {
  return line.size() >= 60 + label.size() && std::string_view(line).substr(60, label.size()) == label;
}

void rtrim(std::string& s) {
  std::size_t n = s.size();
  while (n > 0 && s[n - 1] == ' ') --n;
  s.resize(n);
}

void rtrimFrom(std::string& s, std::size_t start) {
  std::size_t n = s.size();
  while (n > start && s[n - 1] == ' ') --n;
  s.resize(n);
}

bool isBlank(std::string_view s) {
  for (char c : s)
    if (c != ' ') return false;
  return true;
}

/** Characters [pos, pos+len) of s, padded with blanks where s is shorter. */
std::string_view columns(const std::string& s, std::size_t pos, std::size_t len, std::string& scratch) {
  if (pos + len <= s.size()) return std::string_view(s).substr(pos, len);
  scratch.assign(len, ' ');
  if (pos < s.size()) scratch.replace(0, s.size() - pos, s, pos, s.size() - pos);
  return scratch;
}

/** Integer of an I-format field (blanks then digits); -1 when blank or malformed. */
int parseCount(std::string_view field) {
  std::size_t i = 0;
  while (i < field.size() && field[i] == ' ') ++i;
  if (i == field.size()) return -1;
  int v = 0;
  for (; i < field.size(); ++i) {
    if (field[i] < '0' || field[i] > '9') return -1;
    v = v * 10 + (field[i] - '0');
    if (v > 1000000) return -1;
  }
  return v;
}

/** A compact integer: optional '-' and 1..18 digits (fits int64 with room for the sign). */
bool parseCompactInteger(std::string_view s, std::int64_t& value) {
  bool neg = false;
  if (!s.empty() && s[0] == '-') {
    neg = true;
    s.remove_prefix(1);
  }
  if (s.empty() || s.size() > 18) return false;
  std::int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  value = neg ? -v : v;
  return true;
}

void appendInteger(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

constexpr std::int64_t kPow10[] = {1,          10,          100,          1000,          10000,
                                   100000,     1000000,     10000000,     100000000,     1000000000,
                                   10000000000, 100000000000, 1000000000000};

enum class FixedParse { Blank, Ok, Malformed };

/** A RINEX F<width>.<decimals> field (decimal point at width-decimals-1) as an integer in units of
 *  10^-decimals. Accepts "-0.123", "-.123", " .123"; anything else non-blank is malformed. */
FixedParse parseFixed(std::string_view f, int decimals, std::int64_t& value) {
  if (isBlank(f)) return FixedParse::Blank;
  const std::size_t point = f.size() - std::size_t(decimals) - 1;
  if (f[point] != '.') return FixedParse::Malformed;
  std::int64_t frac = 0;
  for (std::size_t i = point + 1; i < f.size(); ++i) {
    if (f[i] < '0' || f[i] > '9') return FixedParse::Malformed;
    frac = frac * 10 + (f[i] - '0');
  }
  std::size_t i = 0;
  while (i < point && f[i] == ' ') ++i;
  bool neg = false;
  if (i < point && f[i] == '-') {
    neg = true;
    ++i;
  }
  std::int64_t ip = 0;
  for (; i < point; ++i) {
    if (f[i] < '0' || f[i] > '9') return FixedParse::Malformed;
    ip = ip * 10 + (f[i] - '0');
  }
  value = ip * kPow10[decimals] + frac;
  if (neg) value = -value;
  return FixedParse::Ok;
}

/** Appends v (units of 10^-decimals) right-aligned as F<width>.<decimals>, with a leading zero
 *  for |v| < 1 ("0.123", "-0.123"). False when it does not fit the width. */
bool appendFixed(std::string& out, std::int64_t v, int width, int decimals) {
  char buf[48];
  int pos = sizeof buf;
  std::uint64_t a = v < 0 ? 0 - std::uint64_t(v) : std::uint64_t(v);
  for (int k = 0; k < decimals; ++k) {
    buf[--pos] = char('0' + a % 10);
    a /= 10;
  }
  buf[--pos] = '.';
  do {
    buf[--pos] = char('0' + a % 10);
    a /= 10;
  } while (a != 0);
  if (v < 0) buf[--pos] = '-';
  const int len = int(sizeof buf) - pos;
  if (len > width) return false;
  out.append(std::size_t(width - len), ' ');
  out.append(buf + pos, std::size_t(len));
  return true;
}

/** Applies a character difference to `ref` in place: ' ' keeps, '&' blanks, others replace;
 *  a difference longer than `ref` extends it. */
void applyTextDiff(std::string& ref, std::string_view diff) {
  const std::size_t n = std::min(ref.size(), diff.size());
  for (std::size_t i = 0; i < n; ++i) {
    const char c = diff[i];
    if (c != ' ') ref[i] = (c == '&') ? ' ' : c;
  }
  for (std::size_t i = n; i < diff.size(); ++i) ref.push_back(diff[i] == '&' ? ' ' : diff[i]);
}

/** Appends the character difference of `cur` against `ref` (positions past `cur` count as blank),
 *  without trailing blanks. `blankAsAmpersand` writes '&' for blanks past the end of `ref` too (the
 *  CRINEX 3 flags of a new satellite). */
void appendTextDiff(std::string& out, std::string_view ref, std::string_view cur, bool blankAsAmpersand) {
  const std::size_t start = out.size();
  const std::size_t n = std::max(ref.size(), cur.size());
  for (std::size_t i = 0; i < n; ++i) {
    const char c = i < cur.size() ? cur[i] : ' ';
    if (i < ref.size())
      out.push_back(c == ref[i] ? ' ' : (c == ' ' ? '&' : c));
    else
      out.push_back(c == ' ' && blankAsAmpersand ? '&' : c);
  }
  rtrimFrom(out, start);
}

/** Difference history of one data field (or the clock) along its arc. d[0] is the value at this
 *  epoch, d[k] its k-th order difference; order -1 means blank (no arc). */
struct DiffState {
  std::int8_t order = -1;
  std::int8_t arcOrder = 0;
  std::array<std::int64_t, kMaxDiffOrder + 1> d{};
};

/** Decoder step: token is "" (blank), "n&v" (arc start) or the difference at the arc's order.
 *  Returns nullptr or the problem. With m the new order, d[m] = x and d[k] = prev.d[k] + d[k+1]. */
const char* integrateField(std::string_view tok, const DiffState* prev, DiffState& cur) {
  if (tok.empty()) {
    cur.order = -1;
    return nullptr;
  }
  std::int64_t x = 0;
  if (tok.size() >= 2 && tok[1] == '&') {
    if (tok[0] < '0' || tok[0] > '9') return "bad arc initialisation (a digit must precede '&')";
    if (!parseCompactInteger(tok.substr(2), x)) return "bad number after an arc initialisation";
    cur.arcOrder = std::int8_t(tok[0] - '0');
    cur.order = 0;
    cur.d[0] = x;
    return nullptr;
  }
  if (!prev || prev->order < 0) return "difference without an arc initialisation (new satellite or blank field before)";
  if (!parseCompactInteger(tok, x)) return "bad difference value";
  const int m = prev->order < prev->arcOrder ? prev->order + 1 : prev->order;
  cur.arcOrder = prev->arcOrder;
  cur.order = std::int8_t(m);
  cur.d[std::size_t(m)] = x;
  for (int k = m - 1; k >= 0; --k)
    if (__builtin_add_overflow(prev->d[std::size_t(k)], cur.d[std::size_t(k) + 1], &cur.d[std::size_t(k)]))
      return "value overflows 64 bits";
  return nullptr;
}

/** Encoder step: appends the token for value v (continuing prev's arc when there is one), with
 *  d[0] = v and d[k] = d[k-1] - prev.d[k-1]. */
void differenceField(std::int64_t v, const DiffState* prev, DiffState& cur, std::string& out) {
  if (prev && prev->order >= 0) {
    const int m = prev->order < prev->arcOrder ? prev->order + 1 : prev->order;
    cur.arcOrder = prev->arcOrder;
    cur.order = std::int8_t(m);
    cur.d[0] = v;
    bool ok = true;
    for (int k = 1; k <= m && ok; ++k)
      ok = !__builtin_sub_overflow(cur.d[std::size_t(k) - 1], prev->d[std::size_t(k) - 1], &cur.d[std::size_t(k)]);
    const std::int64_t dm = cur.d[std::size_t(m)];
    const bool jump = m > 0 && m == cur.arcOrder && (dm > kRestartThreshold || dm < -kRestartThreshold);
    if (ok && !jump) {
      appendInteger(out, dm);
      return;
    }
  }
  cur.arcOrder = kEncoderOrder;
  cur.order = 0;
  cur.d[0] = v;
  out.push_back(char('0' + kEncoderOrder));
  out.push_back('&');
  appendInteger(out, v);
}

/** Observation-type counts from header lines (and from event records that repeat them). */
class ObsTypeTable {
 public:
  ObsTypeTable() { bySystem_.fill(-1); }
  /** Returns nullptr or the problem. */
  const char* parse(const std::string& line, int rinexMajor) {
    if (rinexMajor == 2) {
      if (hasLabel(line, "# / TYPES OF OBSERV") && line.size() > 5 && line[5] != ' ') {
        const int n = parseCount(std::string_view(line).substr(0, 6));
        if (n < 0 || n > kMaxObsTypes) return "bad or too large number of observation types";
        rinex2_ = n;
      }
    } else if (hasLabel(line, "SYS / # / OBS TYPES") && line[0] != ' ') {
      const unsigned char sys = static_cast<unsigned char>(line[0]);
      const int n = parseCount(std::string_view(line).substr(3, 3));
      if (sys >= 128 || n < 0 || n > kMaxObsTypes) return "bad SYS / # / OBS TYPES line";
      bySystem_[sys] = n;
    }
    return nullptr;
  }
  /** Number of types for a satellite id (its system letter in RINEX 3); -1 if undeclared. */
  int count(char system, int rinexMajor) const {
    if (rinexMajor == 2) return rinex2_;
    const unsigned char sys = static_cast<unsigned char>(system);
    return sys < 128 ? bySystem_[sys] : -1;
  }

 private:
  int rinex2_ = -1;
  std::array<int, 128> bySystem_{};
};

/** Where the fields of an epoch line sit for a RINEX major version. */
struct EpochLayout {
  std::size_t flag, count, satList, clock, clockWidth;
  int clockDecimals;
  static EpochLayout forRinex(int major) {
    if (major == 2) return {28, 29, 32, 68, 12, 9};
    return {31, 32, 41, 41, 15, 12};
  }
};

struct SatRecord {
  char id[3] = {' ', ' ', ' '};
  int ntype = 0;
  std::vector<DiffState> fields;
  std::string flags;  // 2*ntype LLI/SSI characters
  bool sameId(const char* other) const { return id[0] == other[0] && id[1] == other[1] && id[2] == other[2]; }
};

/** Index of the satellite `id` with `ntype` types in prev[0..n) (first match, trying `hint` first). */
int findPrevious(const std::vector<SatRecord>& prev, std::size_t n, const char* id, int ntype, std::size_t hint) {
  if (hint < n && prev[hint].sameId(id)) return prev[hint].ntype == ntype ? int(hint) : -1;
  for (std::size_t j = 0; j < n; ++j)
    if (prev[j].sameId(id)) return prev[j].ntype == ntype ? int(j) : -1;
  return -1;
}

/** Write-only streambuf on a gzip file (for .gz outputs). */
class GzOutBuf final : public std::streambuf {
 public:
  explicit GzOutBuf(const std::string& path) : gz_(gzopen(path.c_str(), "wb6")) { setp(buf_, buf_ + sizeof buf_); }
  ~GzOutBuf() override { close(); }
  bool ok() const { return gz_ != nullptr && ok_; }
  bool close() {
    if (!gz_) return ok_;
    sync();
    ok_ = gzclose(gz_) == Z_OK && ok_;
    gz_ = nullptr;
    return ok_;
  }

 protected:
  int sync() override {
    const std::ptrdiff_t n = pptr() - pbase();
    if (n > 0 && gz_ && gzwrite(gz_, pbase(), unsigned(n)) != int(n)) ok_ = false;
    setp(buf_, buf_ + sizeof buf_);
    return ok_ ? 0 : -1;
  }
  int_type overflow(int_type c) override {
    if (sync() != 0) return traits_type::eof();
    if (c != traits_type::eof()) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }

 private:
  gzFile gz_;
  bool ok_ = true;
  char buf_[1 << 16];
};

bool endsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && std::string_view(s).substr(s.size() - suffix.size()) == suffix;
}

/** An output file written under a temporary name and renamed on commit(); gzip when the name ends
 *  in ".gz". Removes the temporary file if not committed. */
class AtomicTextFile {
 public:
  explicit AtomicTextFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp~") {
    if (endsWith(path_, ".gz")) {
      gz_ = std::make_unique<GzOutBuf>(tmp_);
      if (!gz_->ok()) throw InputError(path_, 0, "cannot create output file");
      stream_ = std::make_unique<std::ostream>(gz_.get());
    } else {
      auto f = std::make_unique<std::ofstream>(tmp_, std::ios::binary | std::ios::trunc);
      if (!*f) throw InputError(path_, 0, "cannot create output file");
      stream_ = std::move(f);
    }
  }
  ~AtomicTextFile() {
    if (!committed_) {
      stream_.reset();
      gz_.reset();
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  std::ostream& stream() { return *stream_; }
  void commit() {
    stream_->flush();
    bool ok = bool(*stream_);
    if (gz_) ok = gz_->close() && ok;
    if (auto* f = dynamic_cast<std::ofstream*>(stream_.get())) {
      f->close();
      ok = ok && !f->fail();
    }
    if (!ok) throw InputError(path_, 0, "write error");
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw InputError(path_, 0, "cannot rename the temporary output: " + ec.message());
    committed_ = true;
  }

 private:
  std::string path_, tmp_;
  std::unique_ptr<GzOutBuf> gz_;
  std::unique_ptr<std::ostream> stream_;
  bool committed_ = false;
};

}  // namespace

// ================================================================================================
// Decoder
// ================================================================================================

struct CrxDecoder::State {
  enum class Phase { CrinexHeader, RinexHeader, Data, End };

  std::unique_ptr<LineReader> src;
  Phase phase = Phase::CrinexHeader;
  int crinexVersion = 0;  // 1 or 3
  int rinexMajor = 0;     // 2, 3 or 4
  bool firstRinexLine = true;
  EpochLayout layout{};
  ObsTypeTable types;

  std::string in;          // current compact line
  std::size_t inLine = 0;  // its line number
  std::string epochRef;    // previous epoch line (repaired, without trailing blanks)
  bool mustBeFull = false; // after an event the next epoch line must be a full line
  std::vector<SatRecord> prev, cur;
  std::size_t nPrev = 0;
  DiffState clockPrev, clockCur;
  std::string scratch;

  // Decoded RINEX lines waiting to be returned, with their compact line numbers.
  std::vector<std::string> out;
  std::vector<std::size_t> outSrc;
  std::size_t outCount = 0, outPos = 0, lastLine = 0;

  [[noreturn]] void fail(const std::string& problem) const { throw InputError(src->fileName(), inLine, problem); }

  bool read() {
    if (!src->getLine(in)) return false;
    inLine = src->lineNumber();
    if (in.size() > kMaxCompactLine) fail("line longer than " + std::to_string(kMaxCompactLine) + " characters");
    return true;
  }
  void readOrFail(const char* where) {
    if (!read()) {
      inLine = src->lineNumber() + 1;
      fail(std::string("file ends inside ") + where + " (truncated compact RINEX?)");
    }
  }
  std::string& push() {
    if (outCount == out.size()) {
      out.emplace_back();
      outSrc.push_back(0);
    }
    outSrc[outCount] = inLine;
    std::string& s = out[outCount++];
    s.clear();
    return s;
  }

  void readCrinexHeader();
  bool headerLine(std::string& line);
  bool decodeNext();
  void decodeEvent();
  void decodeEpoch(bool full);
  void decodeClock();
  void decodeSatellite(SatRecord& sat, const SatRecord* before);
  void writeEpochLines(int nsat);
  void writeSatellite(const SatRecord& sat);
};

void CrxDecoder::State::readCrinexHeader() {
  if (!read()) {
    inLine = 1;
    fail("empty file (expected a CRINEX VERS / TYPE line)");
  }
  if (!hasLabel(in, "CRINEX VERS   / TYPE")) fail("not a compact RINEX file (no CRINEX VERS   / TYPE on line 1)");
  if (in.compare(0, 3, "1.0") == 0)
    crinexVersion = 1;
  else if (in.compare(0, 3, "3.0") == 0)
    crinexVersion = 3;
  else
    fail("unsupported CRINEX version '" + in.substr(0, std::min<std::size_t>(in.size(), 9)) + "' (expected 1.0 or 3.0)");
  readOrFail("the CRINEX header");
  if (!hasLabel(in, "CRINEX PROG / DATE")) fail("line 2 is not CRINEX PROG / DATE");
  phase = Phase::RinexHeader;
}

bool CrxDecoder::State::headerLine(std::string& line) {
  readOrFail("the RINEX header");
  if (firstRinexLine) {
    firstRinexLine = false;
    if (!hasLabel(in, "RINEX VERSION / TYPE") || in.size() < 6) fail("expected RINEX VERSION / TYPE after the CRINEX lines");
    rinexMajor = in[5] - '0';
    if (rinexMajor < 2 || rinexMajor > 4) fail("unsupported RINEX version (2.x, 3.x or 4.x expected)");
    if ((crinexVersion == 1) != (rinexMajor == 2))
      fail(crinexVersion == 1 ? "CRINEX 1.0 must hold RINEX 2" : "CRINEX 3.0 must hold RINEX 3 or 4");
    layout = EpochLayout::forRinex(rinexMajor);
  }
  if (const char* problem = types.parse(in, rinexMajor)) fail(problem);
  if (hasLabel(in, "END OF HEADER")) phase = Phase::Data;
  line.swap(in);
  lastLine = inLine;
  return true;
}

bool CrxDecoder::State::decodeNext() {
  outCount = outPos = 0;
  for (;;) {
    if (!read()) return false;
    if (in.empty()) fail("empty line where an epoch line is expected");
    if (crinexVersion == 3 && in[0] == '&') continue;  // escape (comment) line
    if (in[0] == '\x1a') return false;                 // DOS end-of-file mark
    break;
  }
  const char marker = crinexVersion == 1 ? '&' : '>';
  const bool full = in[0] == marker;
  if (full) {
    in[0] = crinexVersion == 1 ? ' ' : '>';
    const char flag = in.size() > layout.flag ? in[layout.flag] : ' ';
    if (flag < '0' || flag > '9') fail("malformed epoch line (no event flag)");
    if (flag != '0' && flag != '1') {
      decodeEvent();
      return true;
    }
  } else if (mustBeFull) {
    fail("after an event the epoch line must be a full (initialised) line");
  }
  decodeEpoch(full);
  return true;
}

void CrxDecoder::State::decodeEvent() {
  // The event line and its special records pass through; the arcs restart at the next epoch.
  push() = in;
  int n = 0;
  if (in.size() > layout.count) {
    n = parseCount(columns(in, layout.count, 3, scratch));
    if (n < 0) n = 0;
  }
  if (n > kMaxSpecialRecords) fail("too many special records");
  for (int i = 0; i < n; ++i) {
    readOrFail("the records of an event");
    if (const char* problem = types.parse(in, rinexMajor)) fail(problem);
    push() = in;
  }
  mustBeFull = true;
}

void CrxDecoder::State::decodeEpoch(bool full) {
  if (full) {
    epochRef.clear();
    nPrev = 0;  // every satellite arc restarts
    mustBeFull = false;
  }
  applyTextDiff(epochRef, in);
  rtrim(epochRef);
  const std::string& e = epochRef;
  const bool v2 = rinexMajor == 2;
  if (e.size() < layout.flag + 1 || e[0] != (v2 ? ' ' : '>') || e[layout.flag - 2] != ' ' || e[layout.flag - 1] != ' ')
    fail("malformed epoch line after applying the difference");
  const char flag = e[layout.flag];
  if (flag != '0' && flag != '1') fail(std::string("event flag '") + flag + "' on a differential epoch line");
  const int nsat = parseCount(columns(e, layout.count, 3, scratch));
  if (nsat < 0 || nsat > kMaxSatellites) fail("bad number of satellites in the epoch line");
  if (e.size() < layout.satList + 3 * std::size_t(nsat)) fail("satellite list shorter than the number of satellites");
  const std::size_t epochLine = inLine;

  decodeClock();

  if (cur.size() < std::size_t(nsat)) cur.resize(std::size_t(nsat));
  for (int i = 0; i < nsat; ++i) {
    SatRecord& sat = cur[std::size_t(i)];
    std::memcpy(sat.id, e.data() + layout.satList + 3 * std::size_t(i), 3);
    sat.ntype = types.count(sat.id[0], rinexMajor);
    if (sat.ntype < 0) {
      if (v2) fail("no # / TYPES OF OBSERV in the header");
      fail(std::string("satellite system '") + sat.id[0] + "' has no SYS / # / OBS TYPES in the header");
    }
  }
  // Satellite lines first (all errors before anything is queued for this epoch).
  for (int i = 0; i < nsat; ++i) {
    SatRecord& sat = cur[std::size_t(i)];
    const int j = findPrevious(prev, nPrev, sat.id, sat.ntype, std::size_t(i));
    readOrFail("an epoch (satellite data line missing)");
    decodeSatellite(sat, j >= 0 ? &prev[std::size_t(j)] : nullptr);
  }
  // Output.
  const std::size_t lastData = inLine;
  inLine = epochLine;
  writeEpochLines(nsat);
  for (int i = 0; i < nsat; ++i) {
    inLine = epochLine + 2 + std::size_t(i);  // the satellite's compact line
    writeSatellite(cur[std::size_t(i)]);
  }
  inLine = lastData;
  prev.swap(cur);
  nPrev = std::size_t(nsat);
  std::swap(clockPrev, clockCur);
}

void CrxDecoder::State::decodeClock() {
  readOrFail("an epoch (receiver clock line missing)");
  if (const char* problem = integrateField(in, &clockPrev, clockCur)) fail(std::string("receiver clock offset: ") + problem);
}

void CrxDecoder::State::decodeSatellite(SatRecord& sat, const SatRecord* before) {
  const std::size_t ntype = std::size_t(sat.ntype);
  sat.fields.resize(ntype);
  std::string_view line(in);
  std::size_t pos = 0;
  for (std::size_t j = 0; j < ntype; ++j) {
    std::string_view tok;
    if (pos < line.size()) {
      std::size_t end = line.find(' ', pos);
      if (end == std::string_view::npos) end = line.size();
      tok = line.substr(pos, end - pos);
      pos = end + 1;  // past the separating blank (or the end)
    }
    const DiffState* p = before ? &before->fields[j] : nullptr;
    if (const char* problem = integrateField(tok, p, sat.fields[j]))
      fail("observation " + std::to_string(j + 1) + " of " + std::string(sat.id, 3) + ": " + problem);
  }
  // LLI/SSI: difference against the satellite's previous characters (blanks for a new one).
  if (before)
    sat.flags = before->flags;
  else
    sat.flags.assign(2 * ntype, ' ');
  if (pos < line.size()) applyTextDiff(sat.flags, line.substr(pos));
  sat.flags.resize(2 * ntype, ' ');  // characters past the last observation are ignored
  if (crinexVersion == 1)            // CRINEX 1: a blank observation has blank flags
    for (std::size_t j = 0; j < ntype; ++j)
      if (sat.fields[j].order < 0) sat.flags[2 * j] = sat.flags[2 * j + 1] = ' ';
}

void CrxDecoder::State::writeEpochLines(int nsat) {
  const std::string& e = epochRef;
  const bool clock = clockCur.order >= 0;
  std::string& first = push();
  const std::size_t head = rinexMajor == 2 ? 68 : 41;
  first.assign(e, 0, std::min(e.size(), head));
  if (clock) {
    first.resize(head, ' ');
    if (!appendFixed(first, clockCur.d[0], int(layout.clockWidth), layout.clockDecimals))
      fail("receiver clock offset out of the RINEX range");
  } else {
    rtrim(first);
  }
  if (rinexMajor == 2) {  // continuation lines: 32 blanks and 12 satellites each
    for (std::size_t k = 68; nsat > 12; nsat -= 12, k += 36) {
      std::string& c = push();
      c.assign(32, ' ');
      if (k < e.size()) c.append(e, k, 36);
    }
  }
}

void CrxDecoder::State::writeSatellite(const SatRecord& sat) {
  const bool v2 = rinexMajor == 2;
  const std::size_t ntype = std::size_t(sat.ntype);
  if (v2 && ntype == 0) return;  // RINEX 2 without observation types has no data lines
  std::string* line = &push();
  if (!v2) line->append(sat.id, 3);
  for (std::size_t j = 0; j < ntype; ++j) {
    const DiffState& f = sat.fields[j];
    if (f.order >= 0) {
      if (!appendFixed(*line, f.d[0], 14, 3))
        fail("observation " + std::to_string(j + 1) + " of " + std::string(sat.id, 3) + " out of the F14.3 range");
    } else {
      line->append(14, ' ');
    }
    line->push_back(sat.flags[2 * j]);
    line->push_back(sat.flags[2 * j + 1]);
    if (v2 && (j + 1) % 5 == 0 && j + 1 < ntype) {  // RINEX 2: five observations per line
      rtrim(*line);
      line = &push();
    }
  }
  rtrim(*line);
}

CrxDecoder::CrxDecoder(std::unique_ptr<LineReader> compactSource) : s_(new State) {
  s_->src = std::move(compactSource);
}
CrxDecoder::~CrxDecoder() = default;

bool CrxDecoder::getLine(std::string& line) {
  State& s = *s_;
  for (;;) {
    switch (s.phase) {
      case State::Phase::CrinexHeader:
        s.readCrinexHeader();
        break;
      case State::Phase::RinexHeader:
        return s.headerLine(line);
      case State::Phase::Data:
        if (s.outPos < s.outCount) {
          line.swap(s.out[s.outPos]);
          s.lastLine = s.outSrc[s.outPos++];
          return true;
        }
        if (!s.decodeNext()) s.phase = State::Phase::End;
        break;
      case State::Phase::End:
        return false;
    }
  }
}

std::size_t CrxDecoder::lineNumber() const { return s_->lastLine; }
const std::string& CrxDecoder::fileName() const { return s_->src->fileName(); }

// ================================================================================================
// Encoder
// ================================================================================================

struct CrxEncoder::State {
  enum class Phase { FirstLine, Header, EpochLine, SatContinuation, SatData, EventRecords, Failed };

  std::ostream& out;
  std::string name;
  std::string date;
  std::size_t lineNo = 0;
  Phase phase = Phase::FirstLine;
  int rinexMajor = 0;
  EpochLayout layout{};
  ObsTypeTable types;
  std::string buf;  // pending output

  // Epoch being collected.
  std::string epochLine;   // first RINEX line of the epoch
  std::string satIds;      // 3 characters per satellite
  int nsat = 0, satsSeen = 0, linesPerSat = 1, lineInSat = 0, recordsLeft = 0;

  // Compression state.
  bool full = true;       // next epoch is written as a full line (start, after events)
  std::string epochRef;   // previous compact epoch line
  std::string compact;    // current compact epoch line
  std::vector<SatRecord> prev, cur;
  std::vector<std::string> obsText;  // per satellite: 16 characters per observation
  std::vector<std::size_t> obsLine;  // per satellite: line number of its first record line
  std::size_t epochLineNo = 0;
  std::size_t nPrev = 0;
  DiffState clockPrev, clockCur;
  std::string scratch, flagsNew;

  State(std::ostream& o, std::string n) : out(o), name(std::move(n)) {}

  [[noreturn]] void fail(const std::string& problem) { failAt(lineNo, problem); }
  [[noreturn]] void failAt(std::size_t line, const std::string& problem) {
    phase = Phase::Failed;
    throw InputError(name, line, problem);
  }
  void emit(std::string_view s) {
    buf.append(s);
    buf.push_back('\n');
    if (buf.size() >= kFlushBytes) flush();
  }
  void flush() {
    out.write(buf.data(), std::streamsize(buf.size()));
    buf.clear();
    if (!out) throw InputError(name, lineNo, "write error on the compact RINEX output");
  }

  void firstLine(const std::string& line);
  void epochStart(const std::string& line);
  void satContinuation(const std::string& line);
  void satData(const std::string& line);
  void addSatelliteId(std::string_view id);
  void encodeEpoch();
  void encodeSatellite(SatRecord& sat, const std::string& obs, std::size_t firstLine, const SatRecord* before);
};

void CrxEncoder::State::firstLine(const std::string& line) {
  if (!hasLabel(line, "RINEX VERSION / TYPE") || line.size() < 21) fail("expected RINEX VERSION / TYPE on line 1");
  if (line[20] != 'O') fail("not a RINEX observation file (file type '" + std::string(1, line[20]) + "')");
  rinexMajor = line[5] - '0';
  if (rinexMajor < 2 || rinexMajor > 4) fail("unsupported RINEX version (2.x, 3.x or 4.x expected)");
  layout = EpochLayout::forRinex(rinexMajor);
  std::string l1 = rinexMajor == 2 ? "1.0" : "3.0";
  l1.resize(20, ' ');
  l1 += "COMPACT RINEX FORMAT";
  l1.resize(60, ' ');
  l1 += "CRINEX VERS   / TYPE";
  emit(l1);
  std::string d = date;
  if (d.empty()) {
    char tmp[32];
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    std::strftime(tmp, sizeof tmp, "%d-%b-%y %H:%M", &utc);
    d = tmp;
  }
  std::string l2 = "gssrtk crx 1.0";
  l2.resize(40, ' ');
  l2 += d;
  l2.resize(60, ' ');
  l2 += "CRINEX PROG / DATE";
  emit(l2);
  phase = Phase::Header;
}

void CrxEncoder::State::epochStart(const std::string& line) {
  const bool v2 = rinexMajor == 2;
  if (line.size() < layout.flag + 1 || line[0] != (v2 ? ' ' : '>') || line[layout.flag - 2] != ' ' ||
      line[layout.flag - 1] != ' ' || line[layout.flag] < '0' || line[layout.flag] > '9')
    fail("malformed epoch line");
  if (line.find('&') != std::string::npos) fail("'&' in an epoch line cannot be compacted");
  const char flag = line[layout.flag];
  const int n = parseCount(columns(line, layout.count, 3, scratch));
  if (flag != '0' && flag != '1') {  // event: the line and its records pass through
    if (v2 && flag == '6') fail("RINEX 2 cycle-slip records (event flag 6) are not supported in compact RINEX");
    if (n > kMaxSpecialRecords) fail("too many special records");
    std::string& l = scratch;
    l = line;
    if (v2) l[0] = '&';
    emit(l);
    recordsLeft = n < 0 ? 0 : n;
    full = true;
    phase = recordsLeft > 0 ? Phase::EventRecords : Phase::EpochLine;
    return;
  }
  if (n < 0 || n > kMaxSatellites) fail("bad number of satellites in the epoch line");
  epochLine = line;
  epochLineNo = lineNo;
  nsat = n;
  satsSeen = 0;
  satIds.clear();
  lineInSat = 0;
  if (v2) {
    const std::size_t onFirst = std::size_t(std::min(n, 12));
    if (line.size() < 32 + 3 * onFirst) fail("satellite list shorter than the number of satellites");
    satIds.assign(line, 32, 3 * onFirst);
    if (!isBlank(columns(line, 32 + 3 * onFirst, 68 - 32 - 3 * onFirst, scratch)))
      fail("unexpected characters after the satellite list");
    if (line.size() > 80 && !isBlank(std::string_view(line).substr(80))) fail("epoch line longer than 80 columns");
    const int ntype = types.count(' ', 2);
    if (ntype < 0) fail("no # / TYPES OF OBSERV in the header");
    linesPerSat = (ntype + 4) / 5;
  } else if (line.size() > 56 && !isBlank(std::string_view(line).substr(56))) {
    fail("unexpected characters after the receiver clock offset");
  }
  if (v2 && n > 12)
    phase = Phase::SatContinuation;
  else if (n > 0 && (!v2 || linesPerSat > 0))
    phase = Phase::SatData;
  else
    encodeEpoch();
}

void CrxEncoder::State::satContinuation(const std::string& line) {
  if (line.find('&') != std::string::npos) fail("'&' in an epoch line cannot be compacted");
  const std::size_t have = satIds.size() / 3;
  const std::size_t k = std::min<std::size_t>(std::size_t(nsat) - have, 12);
  // Proper continuation lines start with 32 blanks; some old files put the list in column 1.
  const std::size_t start = (line.size() > 2 && line[2] != ' ') ? 0 : 32;
  if (line.size() < start + 3 * k) fail("satellite continuation line shorter than the number of satellites");
  if (!isBlank(std::string_view(line).substr(0, start))) fail("malformed satellite continuation line");
  if (!isBlank(std::string_view(line).substr(start + 3 * k))) fail("unexpected characters after the satellite list");
  satIds.append(line, start, 3 * k);
  if (satIds.size() / 3 < std::size_t(nsat)) return;
  if (linesPerSat > 0)
    phase = Phase::SatData;
  else
    encodeEpoch();
}

void CrxEncoder::State::addSatelliteId(std::string_view id) {
  for (std::size_t i = 0; i + 3 <= satIds.size(); i += 3)
    if (std::string_view(satIds).substr(i, 3) == id) fail("satellite " + std::string(id) + " listed twice in one epoch");
  satIds.append(id);
}

void CrxEncoder::State::satData(const std::string& line) {
  const std::size_t i = std::size_t(satsSeen);
  if (obsText.size() <= i) {
    obsText.resize(i + 1);
    obsLine.resize(i + 1);
  }
  std::string& obs = obsText[i];
  if (lineInSat == 0) obsLine[i] = lineNo;
  if (rinexMajor == 2) {
    if (lineInSat == 0) {
      obs.clear();
      if (i == 0)  // duplicates are checked once the whole list is known
        for (std::size_t a = 0; a < satIds.size(); a += 3)
          for (std::size_t b = a + 3; b < satIds.size(); b += 3)
            if (satIds.compare(a, 3, satIds, b, 3) == 0) fail("satellite " + satIds.substr(a, 3) + " listed twice in one epoch");
    }
    const int ntype = types.count(' ', 2);
    const std::size_t onLine = std::size_t(std::min(5, ntype - 5 * lineInSat));
    if (line.size() > 16 * onLine && !isBlank(std::string_view(line).substr(16 * onLine)))
      fail("more observations on the line than # / TYPES OF OBSERV declares");
    obs.append(columns(line, 0, 16 * onLine, scratch));
    if (++lineInSat < linesPerSat) return;
    lineInSat = 0;
  } else {
    if (line.size() < 3) fail("satellite data line too short");
    const std::string_view id = std::string_view(line).substr(0, 3);
    if (id.find('&') != std::string_view::npos) fail("'&' in a satellite id cannot be compacted");
    const int ntype = types.count(line[0], rinexMajor);
    if (ntype < 0) fail("satellite system '" + std::string(1, line[0]) + "' has no SYS / # / OBS TYPES in the header");
    addSatelliteId(id);
    const std::size_t width = 16 * std::size_t(ntype);
    if (line.size() > 3 + width && !isBlank(std::string_view(line).substr(3 + width)))
      fail("more observations than SYS / # / OBS TYPES declares");
    obs.assign(columns(line, 3, width, scratch));
  }
  if (++satsSeen == nsat) encodeEpoch();
}

void CrxEncoder::State::encodeEpoch() {
  const bool v2 = rinexMajor == 2;
  // Compact epoch line: RINEX 2 columns 1-32, RINEX 3 columns 1-41, then the satellite list.
  compact.assign(columns(epochLine, 0, layout.satList, scratch));
  compact += satIds;
  rtrim(compact);

  std::int64_t clockValue = 0;
  const FixedParse clock = parseFixed(columns(epochLine, layout.clock, layout.clockWidth, scratch), layout.clockDecimals, clockValue);
  if (clock == FixedParse::Malformed) failAt(epochLineNo, "receiver clock offset is not F" + std::to_string(layout.clockWidth) + "." + std::to_string(layout.clockDecimals));

  std::string& line = scratch;
  if (full) {
    line = compact;
    if (v2) line[0] = '&';
    nPrev = 0;
    clockPrev.order = -1;
    full = false;
  } else {
    line.clear();
    appendTextDiff(line, epochRef, compact, false);
  }
  emit(line);
  epochRef.swap(compact);

  line.clear();
  if (clock == FixedParse::Ok)
    differenceField(clockValue, &clockPrev, clockCur, line);
  else
    clockCur.order = -1;
  emit(line);

  if (cur.size() < std::size_t(nsat)) cur.resize(std::size_t(nsat));
  if (obsText.size() < std::size_t(nsat)) {
    obsText.resize(std::size_t(nsat));
    obsLine.resize(std::size_t(nsat));
  }
  for (int i = 0; i < nsat; ++i) {
    SatRecord& sat = cur[std::size_t(i)];
    std::memcpy(sat.id, satIds.data() + 3 * i, 3);
    sat.ntype = types.count(sat.id[0], rinexMajor);
    const int j = findPrevious(prev, nPrev, sat.id, sat.ntype, std::size_t(i));
    encodeSatellite(sat, obsText[std::size_t(i)], obsLine[std::size_t(i)], j >= 0 ? &prev[std::size_t(j)] : nullptr);
  }
  prev.swap(cur);
  nPrev = std::size_t(nsat);
  std::swap(clockPrev, clockCur);
  phase = Phase::EpochLine;
}

void CrxEncoder::State::encodeSatellite(SatRecord& sat, const std::string& obs, std::size_t firstLine, const SatRecord* before) {
  const std::size_t ntype = std::size_t(sat.ntype);
  const bool v2 = rinexMajor == 2;
  sat.fields.resize(ntype);
  sat.flags.clear();
  std::string& line = scratch;
  line.clear();
  for (std::size_t j = 0; j < ntype; ++j) {
    const std::string_view slot = std::string_view(obs).substr(16 * j, 16);
    std::int64_t v = 0;
    const FixedParse f = parseFixed(slot.substr(0, 14), 3, v);
    const std::size_t recordLine = firstLine + (v2 ? j / 5 : 0);
    if (f == FixedParse::Malformed)
      failAt(recordLine, "observation " + std::to_string(j + 1) + " of " + std::string(sat.id, 3) + " is not F14.3: '" + std::string(slot.substr(0, 14)) + "'");
    if (j > 0) line.push_back(' ');
    if (f == FixedParse::Ok)
      differenceField(v, before ? &before->fields[j] : nullptr, sat.fields[j], line);
    else
      sat.fields[j].order = -1;
    char lli = slot[14], ssi = slot[15];
    if (lli == '&' || ssi == '&') failAt(recordLine, "'&' as LLI/SSI cannot be compacted");
    if (v2 && f == FixedParse::Blank) lli = ssi = ' ';  // CRINEX 1: blank observation, blank flags
    sat.flags.push_back(lli);
    sat.flags.push_back(ssi);
  }
  line.push_back(' ');
  if (before)
    appendTextDiff(line, before->flags, sat.flags, false);
  else if (v2)
    appendTextDiff(line, std::string_view(), sat.flags, false);
  else  // CRINEX 3 new satellite: every character written, blanks as '&'
    appendTextDiff(line, std::string_view(), sat.flags, true);
  rtrim(line);
  emit(line);
}

CrxEncoder::CrxEncoder(std::ostream& out, std::string sourceName) : s_(new State(out, std::move(sourceName))) {}
CrxEncoder::CrxEncoder(std::ostream& out, std::string sourceName, std::string programDate) : CrxEncoder(out, std::move(sourceName)) {
  s_->date = std::move(programDate);
}
CrxEncoder::~CrxEncoder() = default;

void CrxEncoder::putLine(const std::string& rinexLine) {
  State& s = *s_;
  ++s.lineNo;
  switch (s.phase) {
    case State::Phase::FirstLine:
      s.firstLine(rinexLine);
      s.emit(rinexLine);
      break;
    case State::Phase::Header:
      if (const char* problem = s.types.parse(rinexLine, s.rinexMajor)) s.fail(problem);
      s.emit(rinexLine);
      if (hasLabel(rinexLine, "END OF HEADER")) s.phase = State::Phase::EpochLine;
      break;
    case State::Phase::EpochLine:
      s.epochStart(rinexLine);
      break;
    case State::Phase::SatContinuation:
      s.satContinuation(rinexLine);
      break;
    case State::Phase::SatData:
      s.satData(rinexLine);
      break;
    case State::Phase::EventRecords:
      if (const char* problem = s.types.parse(rinexLine, s.rinexMajor)) s.fail(problem);
      s.emit(rinexLine);
      if (--s.recordsLeft == 0) s.phase = State::Phase::EpochLine;
      break;
    case State::Phase::Failed:
      throw InputError(s.name, s.lineNo, "encoder stopped after an earlier error");
  }
}

void CrxEncoder::finish() {
  State& s = *s_;
  ++s.lineNo;
  switch (s.phase) {
    case State::Phase::FirstLine:
      s.fail("empty file");
    case State::Phase::Header:
      s.fail("file ends inside the header (no END OF HEADER)");
    case State::Phase::SatContinuation:
    case State::Phase::SatData:
      s.fail("file ends inside an epoch");
    case State::Phase::EventRecords:
      s.fail("file ends inside the records of an event");
    case State::Phase::Failed:
      throw InputError(s.name, s.lineNo, "encoder stopped after an earlier error");
    case State::Phase::EpochLine:
      break;
  }
  s.flush();
  s.out.flush();
}

// ================================================================================================
// Files
// ================================================================================================

void compressRinexFile(const std::string& rinexPath, const std::string& crxPath) {
  auto reader = openRinexText(rinexPath);
  AtomicTextFile file(crxPath);
  CrxEncoder encoder(file.stream(), reader->fileName());
  std::string line;
  while (reader->getLine(line)) encoder.putLine(line);
  encoder.finish();
  file.commit();
}

void decompressCrxFile(const std::string& crxPath, const std::string& rinexPath) {
  CrxDecoder decoder(std::make_unique<FileLineReader>(crxPath));
  AtomicTextFile file(rinexPath);
  std::ostream& os = file.stream();
  std::string line, buf;
  while (decoder.getLine(line)) {
    buf += line;
    buf.push_back('\n');
    if (buf.size() >= kFlushBytes) {
      os.write(buf.data(), std::streamsize(buf.size()));
      buf.clear();
    }
  }
  os.write(buf.data(), std::streamsize(buf.size()));
  file.commit();
}

}  // namespace gss::gnss
