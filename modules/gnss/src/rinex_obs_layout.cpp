#include "rinex_obs_layout.h"

namespace gss::gnss::rinex {

namespace {
bool isBandDigit(char c) { return c >= '1' && c <= '9'; }
bool isAttributeLetter(char c) { return c >= 'A' && c <= 'Z'; }
}  // namespace

bool isSignalObsType(const std::string& t) {
  if (t.size() != 3 || !isBandDigit(t[1]) || !isAttributeLetter(t[2])) return false;
  const ObsKind k = obsKindFromLetter(t[0]);
  // 'P' is a RINEX 2 letter only; a RINEX 3 type must say C, L, D or S.
  return t[0] != 'P' && (k == ObsKind::Code || k == ObsKind::Phase || k == ObsKind::Doppler || k == ObsKind::Strength);
}

void ObsLayout::build(const std::vector<std::string>& types) {
  clear();
  fields_.resize(types.size());
  for (std::size_t i = 0; i < types.size(); ++i) {
    const std::string& t = types[i];
    if (!isSignalObsType(t)) continue;
    const SignalCode code{t[1], t[2]};
    std::size_t s = 0;
    while (s < codes_.size() && codes_[s] != code) ++s;
    if (s == codes_.size()) codes_.push_back(code);
    fields_[i].signal = int16_t(s);
    fields_[i].kind = obsKindFromLetter(t[0]);
  }
}

}  // namespace gss::gnss::rinex
