#pragma once
// Output sigmas with and without a covariance-only change (GssmOptions::correlationTime_s): the
// positions must be the same, and the mean ratio of the covariance traces says how much it widened.
#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "gss/rtk/fbkf_combiner.h"

namespace gss::graph::test_support {

/** Mean trace(on) / trace(off) over the epochs [skip, size - skip), expecting equal positions
 *  there (and equal, more than 2 * skip + 100, epochs; 0 otherwise). */
inline double meanCovarianceRatio(const std::vector<rtk::CombinedEpoch>& on, const std::vector<rtk::CombinedEpoch>& off,
                                  std::size_t skip = 50) {
  EXPECT_EQ(on.size(), off.size());
  EXPECT_GT(on.size(), 2 * skip + 100);
  if (on.size() != off.size() || on.size() <= 2 * skip + 100) return 0.0;
  double ratio = 0;
  for (std::size_t k = skip; k < on.size() - skip; ++k) {
    EXPECT_EQ(on[k].position_m, off[k].position_m) << k;
    ratio += on[k].covariance_m2.trace() / off[k].covariance_m2.trace() / double(on.size() - 2 * skip);
  }
  return ratio;
}

}  // namespace gss::graph::test_support
