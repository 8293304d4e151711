#pragma once
/** @file flag_runs.h
 *  Maximal runs of equal flags over a sequence of positions (internal to the graph module): the
 *  DD-less runs of the builder's gap rules and the fixed runs of the Q=1 label. */
#include <cstddef>
#include <utility>
#include <vector>

namespace gss::graph {

/** The maximal runs [a, b] (inclusive) of indices i with bool(flags[i]) == value, in order. */
inline std::vector<std::pair<std::size_t, std::size_t>> flagRuns(const std::vector<char>& flags, bool value) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t a = 0; a < flags.size(); ++a) {
    if (bool(flags[a]) != value) continue;
    std::size_t b = a;
    while (b + 1 < flags.size() && bool(flags[b + 1]) == value) ++b;
    runs.emplace_back(a, b);
    a = b;
  }
  return runs;
}

}  // namespace gss::graph
