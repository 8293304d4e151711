#include "gss/rtk/rtk_options.h"

#include <cstring>

namespace gss::rtk {

const char* toString(ArMode m) {
  switch (m) {
    case ArMode::Off: return "off";
    case ArMode::Continuous: return "continuous";
    case ArMode::Instantaneous: return "instantaneous";
    case ArMode::FixAndHold: return "fix-and-hold";
  }
  return "?";
}

bool parseArMode(const char* text, ArMode& out) {
  for (ArMode m : {ArMode::Off, ArMode::Continuous, ArMode::Instantaneous, ArMode::FixAndHold})
    if (std::strcmp(text, toString(m)) == 0) {
      out = m;
      return true;
    }
  return false;
}

}  // namespace gss::rtk
