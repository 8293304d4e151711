#pragma once
/** @file median.h
 *  The median the robust tests use: the element of rank n/2 (the upper one of an even count, no
 *  averaging), found in O(n) by partial sorting. */
#include <algorithm>
#include <cstddef>
#include <vector>

namespace gss::gnss {

/** The element of rank size/2 of `v` (reordered in place); `v` must not be empty. */
template <class T>
T medianInPlace(std::vector<T>& v) {
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace gss::gnss
