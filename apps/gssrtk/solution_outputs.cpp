#include "solution_outputs.h"

#include "gss/gnss/error.h"
#include "obs_plugin.h"

namespace gss::app {

io::SolutionOutputSet openSolutionOutputs(const SolveArgs& a, io::SolutionMeta meta,
                                          const std::optional<Eigen::Vector3d>& basePosition_m) {
  if (a.origin_m) {
    meta.origin_ecef_m = a.origin_m;
    meta.originSource = "--origin";
  } else if (basePosition_m) {
    meta.origin_ecef_m = basePosition_m;
    meta.originSource = "base position";
  }
  io::SolutionOutputSet set;
  set.setMeta(std::move(meta));
  for (const OutputSpec& o : a.outputs) {
    if (!io::needsMrpt(o.format)) {
      set.add(io::makeSolutionWriter(o.format, o.path));
      continue;
    }
    const auto& plugin = rawlogPlugin();
    if (!plugin.openSolutionWriter)
      throw gnss::InputError(o.path, 0, "the rawlog plugin cannot write solution outputs (rebuild it)");
    set.add(plugin.openSolutionWriter(io::toString(o.format), o.path));
  }
  return set;
}

std::string outputList(const SolveArgs& a) {
  std::string s;
  for (const OutputSpec& o : a.outputs) s += (s.empty() ? "" : ", ") + o.path;
  return s;
}

}  // namespace gss::app
