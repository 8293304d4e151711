#pragma once
/** @file tum_writer.h
 *  TUM RGB-D trajectory format for evo and mapping tools: one line per epoch,
 *    t x y z qx qy qz qw
 *  t = GPS seconds since 1980-01-06 (GPST, no leap seconds), x y z = east, north, up [m] in the
 *  local tangent frame at the origin, identity orientation (0 0 0 1: GNSS gives no attitude).
 *  Values are separated by one space and lines carry no trailing space, as evo's reader
 *  (csv reader with delimiter ' ') requires; the origin is stated in leading '#' lines, which evo's
 *  read_tum_trajectory_file skips (comment_str "#"). */
#include <optional>
#include <string>

#include "gss/io/local_frame.h"
#include "gss/io/solution_writer.h"

namespace gss::io {

class TumWriter final : public TextSolutionWriter {
 public:
  explicit TumWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  /** Throws std::invalid_argument when meta has no origin. */
  void appendHeader(const SolutionMeta& meta, std::string& out) override;
  bool appendRecord(const PosRecord& r, std::string& out) override;

 private:
  std::optional<LocalFrame> frame_;
};

}  // namespace gss::io
