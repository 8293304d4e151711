#include "gss/io/solution_output_set.h"

#include <filesystem>

namespace gss::io {

void SolutionOutputSet::writeHeaders() {
  for (auto& w : writers_) w->writeHeader(meta_);
  headersWritten_ = true;
}

bool SolutionOutputSet::write(const PosRecord& r) {
  if (!isWritableRecord(r)) return false;
  if (!headersWritten_) {
    if (!meta_.origin_ecef_m) {
      meta_.origin_ecef_m = r.position_m;
      meta_.originSource = "first solution";
    }
    writeHeaders();
  }
  for (auto& w : writers_) w->write(r);
  ++written_;
  return true;
}

void SolutionOutputSet::commitAll() {
  if (!headersWritten_) {
    if (!meta_.origin_ecef_m) {  // no record at all: a placeholder that says so
      meta_.origin_ecef_m = Eigen::Vector3d(6378137.0, 0.0, 0.0);
      meta_.originSource = "placeholder: no solution";
    }
    writeHeaders();
  }
  for (auto& w : writers_) w->finish();
  std::size_t published = 0;
  try {
    for (; published < writers_.size(); ++published) writers_[published]->publish();
  } catch (...) {
    std::error_code ec;
    for (std::size_t i = 0; i < published; ++i) std::filesystem::remove(writers_[i]->path(), ec);
    throw;
  }
}

}  // namespace gss::io
