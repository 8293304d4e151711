#pragma once
/** @file rinex_obs_fields.h
 *  Fixed-column field parsing for RINEX text (internal to gss_gnss). Every accessor is bounded by
 *  the line length: a field that starts beyond the end of the line reads as blank, a field cut
 *  short by the end of the line is read from what is there (RINEX writers drop trailing blanks).
 *
 *  Numbers are parsed by hand: the digits are gathered into an integer mantissa m and the value is
 *  m / 10^d (d = digits after the point). For up to 15 significant digits both m and 10^d are exact
 *  doubles, so the one division is correctly rounded: the same double strtod() would return. */
#include <cstddef>
#include <cstdint>
#include <string>

namespace gss::gnss::rinex {

/** Result of reading one fixed-width field. */
enum class FieldStatus : uint8_t { Blank, Ok, Bad };

/** A decimal number split into its parts, so that time tags keep their fraction exactly. */
struct Decimal {
  bool negative = false;
  uint64_t integerPart = 0;
  uint64_t fractionDigits = 0;  ///< the digits after the point as an integer
  int numFractionDigits = 0;
};

constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10,
                             1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19};
constexpr uint64_t kPow10Int[] = {1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull,
                                  100000000ull, 1000000000ull, 10000000000ull, 100000000000ull,
                                  1000000000000ull, 10000000000000ull, 100000000000000ull,
                                  1000000000000000ull, 10000000000000000ull, 100000000000000000ull,
                                  1000000000000000000ull};
constexpr std::size_t kMaxFieldWidth = 18;  ///< keeps every mantissa below 10^18 (no overflow)

/** The characters [col, col+width) of `line` that exist: pointer and clipped length. */
inline std::size_t clipField(const std::string& line, std::size_t col, std::size_t width, const char*& p) {
  if (col >= line.size()) { p = nullptr; return 0; }
  p = line.data() + col;
  const std::size_t avail = line.size() - col;
  return avail < width ? avail : width;
}

/** Parses "[blanks][sign]digits[.digits][blanks]" (either digit group may be empty, not both).
 *  Width must not exceed kMaxFieldWidth. */
inline FieldStatus parseDecimal(const char* p, std::size_t n, Decimal& out) {
  std::size_t i = 0;
  while (i < n && p[i] == ' ') ++i;
  if (i == n) return FieldStatus::Blank;
  out = Decimal{};
  if (p[i] == '-' || p[i] == '+') { out.negative = p[i] == '-'; ++i; }
  int digits = 0;
  while (i < n && p[i] >= '0' && p[i] <= '9') { out.integerPart = out.integerPart * 10 + uint64_t(p[i] - '0'); ++i; ++digits; }
  if (i < n && p[i] == '.') {
    ++i;
    while (i < n && p[i] >= '0' && p[i] <= '9') {
      out.fractionDigits = out.fractionDigits * 10 + uint64_t(p[i] - '0');
      ++out.numFractionDigits;
      ++i;
      ++digits;
    }
  }
  if (digits == 0) return FieldStatus::Bad;
  while (i < n && p[i] == ' ') ++i;
  return i == n ? FieldStatus::Ok : FieldStatus::Bad;
}

inline double decimalValue(const Decimal& d) {
  const double m = double(d.integerPart * kPow10Int[d.numFractionDigits] + d.fractionDigits);
  const double v = d.numFractionDigits > 0 ? m / kPow10[d.numFractionDigits] : m;
  return d.negative ? -v : v;
}

/** Floating-point field (Fw.d). Blank -> Blank, `out` untouched. */
inline FieldStatus parseDouble(const std::string& line, std::size_t col, std::size_t width, double& out) {
  const char* p;
  const std::size_t n = clipField(line, col, width, p);
  if (n == 0) return FieldStatus::Blank;
  Decimal d;
  const FieldStatus st = parseDecimal(p, n, d);
  if (st == FieldStatus::Ok) out = decimalValue(d);
  return st;
}

/** Integer field (Iw): digits only, optional sign. */
inline FieldStatus parseInt(const std::string& line, std::size_t col, std::size_t width, int& out) {
  const char* p;
  const std::size_t n = clipField(line, col, width, p);
  if (n == 0) return FieldStatus::Blank;
  Decimal d;
  const FieldStatus st = parseDecimal(p, n, d);
  if (st != FieldStatus::Ok) return st;
  for (std::size_t i = 0; i < n; ++i)
    if (p[i] == '.') return FieldStatus::Bad;
  if (d.integerPart > 1000000000ull) return FieldStatus::Bad;
  out = d.negative ? -int(d.integerPart) : int(d.integerPart);
  return FieldStatus::Ok;
}

/** A single-character field (blank when past the end of the line). */
inline char charAt(const std::string& line, std::size_t col) { return col < line.size() ? line[col] : ' '; }

/** Text field with trailing blanks removed (leading blanks kept: RINEX strings are left-aligned). */
inline std::string textField(const std::string& line, std::size_t col, std::size_t width) {
  const char* p;
  std::size_t n = clipField(line, col, width, p);
  while (n > 0 && (p[n - 1] == ' ' || p[n - 1] == '\t')) --n;
  return n > 0 ? std::string(p, n) : std::string();
}

/** Text field with leading and trailing blanks removed. */
inline std::string trimmedField(const std::string& line, std::size_t col, std::size_t width) {
  std::string s = textField(line, col, width);
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

/** The field as it appears, printable characters only, for error messages. */
inline std::string quoteField(const std::string& line, std::size_t col, std::size_t width) {
  const char* p;
  const std::size_t n = clipField(line, col, width, p);
  std::string s = "'";
  for (std::size_t i = 0; i < n; ++i) s += (p[i] >= 32 && p[i] < 127) ? p[i] : '?';
  return s + "'";
}

}  // namespace gss::gnss::rinex
