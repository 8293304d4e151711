#include "gss/io/tum_writer.h"

#include <cstdio>
#include <stdexcept>

#include "gss/io/csv_solution_writer.h"

namespace gss::io {

void TumWriter::appendHeader(const SolutionMeta& meta, std::string& out) {
  if (!meta.origin_ecef_m) throw std::invalid_argument("TUM output " + path() + " needs an origin");
  frame_.emplace(*meta.origin_ecef_m);
  out += "# " + meta.program + " solution, mode " + meta.mode + "\n";
  out += originComment(*frame_, meta.originSource) + "\n";
  out += "# t x y z qx qy qz qw: t GPS seconds since 1980-01-06 (GPST), x y z east north up [m] at the origin\n";
}

bool TumWriter::appendRecord(const PosRecord& r, std::string& out) {
  if (!frame_) return false;
  const Eigen::Vector3d enu = frame_->toEnu(r.position_m);
  char buf[160];
  // A double of ~1.4e9 s still resolves 0.3 us: enough for the 6 printed decimals.
  const double t_s = double(r.time.wholeSeconds()) + r.time.fraction();
  std::snprintf(buf, sizeof buf, "%.6f %.4f %.4f %.4f 0 0 0 1\n", t_s, printable(enu.x(), 4), printable(enu.y(), 4),
                printable(enu.z(), 4));
  out += buf;
  return true;
}

}  // namespace gss::io
