#include "gss/gnss/satellite.h"

#include <cctype>
#include <cstdio>

namespace gss::gnss {

namespace {
constexpr char kLetters[kNumSystems] = {'G', 'R', 'E', 'C', 'J', 'S', 'I'};
constexpr const char* kNames[kNumSystems] = {"GPS", "GLONASS", "Galileo", "BeiDou", "QZSS", "SBAS", "IRNSS"};
constexpr int kMaxPrn[kNumSystems] = {40, 32, 40, 64, 10, 39, 14};
int firstIndex(GnssSystem sys) {
  int idx = 0;
  for (int i = 0; i < int(sys); ++i) idx += kMaxPrn[i];
  return idx;
}
}  // namespace

char systemLetter(GnssSystem sys) { return kLetters[int(sys)]; }
const char* systemName(GnssSystem sys) { return kNames[int(sys)]; }
int maxPrn(GnssSystem sys) { return kMaxPrn[int(sys)]; }

bool systemFromLetter(char c, GnssSystem& out) {
  if (c == ' ') { out = GnssSystem::GPS; return true; }
  for (int i = 0; i < kNumSystems; ++i)
    if (kLetters[i] == c) { out = GnssSystem(i); return true; }
  return false;
}

bool isPositioningSystem(GnssSystem sys) { return sys != GnssSystem::SBAS && sys != GnssSystem::IRNSS; }

std::string SatId::toString() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%c%02d", systemLetter(sys), int(prn));
  return buf;
}

bool SatId::parse(const char* s, SatId& out) {
  GnssSystem sys;
  if (!systemFromLetter(s[0], sys)) return false;  // ' ' reads as GPS (RINEX 2 " 12")
  int prn = 0, digits = 0;
  for (int i = 1; i <= 2; ++i) {
    const char c = s[i];
    if (c == ' ' && digits == 0) continue;
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    prn = prn * 10 + (c - '0');
    ++digits;
  }
  if (digits == 0) return false;
  out = SatId(sys, prn);
  return out.valid();
}

int SatId::denseIndex() const { return firstIndex(sys) + prn - 1; }

SatId SatId::fromDenseIndex(int index) {
  for (int i = 0; i < kNumSystems; ++i) {
    if (index < kMaxPrn[i]) return SatId(GnssSystem(i), index + 1);
    index -= kMaxPrn[i];
  }
  return SatId();
}

bool parseSystemMask(const std::string& text, SystemMask& out) {
  SystemMask m = 0;
  for (char c : text) {
    if (c == ',' || c == ' ' || c == '+') continue;
    GnssSystem s;
    if (c == ' ' || !systemFromLetter(char(std::toupper(static_cast<unsigned char>(c))), s)) return false;
    m |= systemBit(s);
  }
  if (m == 0) return false;
  out = m;
  return true;
}

std::string systemMaskToString(SystemMask mask) {
  std::string s;
  for (int i = 0; i < kNumSystems; ++i)
    if (mask & (1u << i)) {
      if (!s.empty()) s += ',';
      s += kLetters[i];
    }
  return s;
}

bool SatelliteSet::parse(const std::string& text, std::string* bad) {
  SatelliteSet out;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ' ' || text[i] == ',' || text[i] == '\t') {
      ++i;
      continue;
    }
    const std::size_t end = text.find_first_of(" ,\t", i);
    const std::string token = text.substr(i, end == std::string::npos ? std::string::npos : end - i);
    i = end == std::string::npos ? text.size() : end;
    SatId sat;
    if (token.size() != 3 || token[0] == ' ' || !SatId::parse(token.c_str(), sat) || !sat.valid()) {
      if (bad) *bad = token;
      return false;
    }
    out.insert(sat);
  }
  *this = out;
  return true;
}

std::string SatelliteSet::toString() const {
  std::string s;
  for (int k = 0; k < kMaxSatIndex; ++k)
    if (bits_.test(std::size_t(k))) {
      if (!s.empty()) s += ',';
      s += SatId::fromDenseIndex(k).toString();
    }
  return s;
}

}  // namespace gss::gnss
