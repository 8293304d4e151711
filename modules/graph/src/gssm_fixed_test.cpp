#include "gss/graph/gssm_fixed_test.h"

#include "flag_runs.h"

#include <algorithm>
#include <cmath>

namespace gss::graph {

std::vector<char> runsOfAtLeast(const std::vector<char>& passes, std::size_t minRun) {
  std::vector<char> out(passes.size(), 0);
  for (const auto& [a, b] : flagRuns(passes, true))
    if (b - a + 1 >= minRun) std::fill(out.begin() + std::ptrdiff_t(a), out.begin() + std::ptrdiff_t(b) + 1, char(1));
  return out;
}

void FixedDdTest::observe(const FixedDdResiduals& r) {
  if (!enabled() || r.count <= 0) return;
  const double u = r.chiSquare / medians_.at(r.count);
  const int bin = u > 0 ? int(std::floor((std::log10(u) - kLogMin) / kBinWidth)) : 0;
  ++histogram_[std::size_t(std::clamp(bin, 0, kBins - 1))];
  ++observed_;
}

double FixedDdTest::level() const {
  if (observed_ < uint32_t(kMinObserved)) return 1.0;
  uint32_t below = 0;
  for (int b = 0; b < kBins; ++b) {
    below += histogram_[std::size_t(b)];
    if (2 * below >= observed_) return std::max(1.0, std::pow(10.0, kLogMin + (b + 0.5) * kBinWidth));
  }
  return 1.0;
}

bool FixedDdTest::passes(const FixedDdResiduals& r) {
  if (!enabled() || r.count <= 0) return true;
  return r.chiSquare / level() <= limits_.at(r.count);
}

}  // namespace gss::graph
