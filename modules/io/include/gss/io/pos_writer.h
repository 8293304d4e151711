#pragma once
/** @file pos_writer.h
 *  RTKLIB-compatible solution file (.pos), ECEF x/y/z flavour with GPS week + time of week:
 *    % header lines (program, inputs, mode, options)
 *    %  GPST          x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m) ... age(s)  ratio
 *    2320 116400.000  -3817692.0397   3562848.2965   3650171.3688   5  42   3.9675 ...   0.00    0.0
 *  Widths as RTKLIB's writer: week %4d, tow %10.3f, x/y/z %14.4f, Q and ns %3d, standard deviations
 *  %8.4f, age %6.2f, ratio %6.1f; sdxy/sdyz/sdzx are the signed square roots of the covariances
 *  (sign(c) sqrt|c|). The file is written under a temporary name and renamed by commit(); a writer
 *  destroyed without commit() removes the temporary file, so failures leave nothing behind. */
#include <string>

#include "gss/io/solution_record.h"
#include "gss/io/solution_writer.h"

namespace gss::io {

/** Formats one record line (no newline); false if a value is not finite (nothing is written). */
bool formatPosRecord(const PosRecord& r, std::string& line);
/** The column caption line. */
std::string posColumnCaption();

/** "wwww ssssss.sss": GPS week and time of week rounded to the millisecond first, so that
 *  604799.9996 reads as the next week. Appended to `out`. */
void appendPosWeekTow(const gnss::GpsTime& t, std::string& out);
/** The '%' lines of a .pos header: program, inputs, mode, options, the coordinate legend line
 *  `legend` and the column caption. */
void appendPosHeader(const PosHeader& h, const char* legend, const std::string& caption, std::string& out);

class PosWriter final : public TextSolutionWriter {
 public:
  /** Opens `path` + ".tmp~"; throws gnss::InputError when it cannot be created. */
  explicit PosWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  void appendHeader(const SolutionMeta& meta, std::string& out) override;
  bool appendRecord(const PosRecord& r, std::string& out) override;
};

}  // namespace gss::io
