#pragma once
/** @file arc_union.h
 *  Union-find over arc ids with path halving (internal to the graph module): the connected
 *  components of arcs linked by DD groups, for the gauge of the global graph and of the window. */
#include <cstdint>
#include <numeric>
#include <vector>

namespace gss::graph {

class ArcUnion {
 public:
  ArcUnion() = default;
  explicit ArcUnion(std::size_t n) { reset(n); }
  void reset(std::size_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), 0u);
  }
  uint32_t find(uint32_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void join(uint32_t a, uint32_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace gss::graph
