#pragma once
// Internal to gss_sim: median of small non-negative counts (satellites per epoch) in O(1) memory.
#include <algorithm>
#include <array>
#include <cstddef>

namespace gss::sim {

class CountHistogram {
 public:
  void add(int n) { ++bins_[std::size_t(std::clamp(n, 0, 127))], ++total_; }
  double median() const {
    std::size_t acc = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i)
      if ((acc += bins_[i]) * 2 >= total_ && total_ > 0) return double(i);
    return 0;
  }

 private:
  std::array<std::size_t, 128> bins_{};
  std::size_t total_ = 0;
};

}  // namespace gss::sim
