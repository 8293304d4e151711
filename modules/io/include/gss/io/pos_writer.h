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
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/time.h"

namespace gss::io {

/** Solution quality flag as RTKLIB's Q column. */
enum class SolutionQuality : int { None = 0, Fix = 1, Float = 2, Sbas = 3, Dgps = 4, Single = 5, Ppp = 6 };

struct PosHeader {
  std::string program;                  ///< e.g. "gssrtk 0.1.0"
  std::vector<std::string> inputFiles;
  std::string mode;                     ///< e.g. "single"
  std::vector<std::string> options;     ///< "key = value" lines
};

struct PosRecord {
  gnss::GpsTime time;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
  SolutionQuality quality = SolutionQuality::Single;
  int numSatellites = 0;
  double age_s = 0.0;
  double ratio = 0.0;
};

/** Formats one record line (no newline); false if a value is not finite (nothing is written). */
bool formatPosRecord(const PosRecord& r, std::string& line);
/** The column caption line. */
std::string posColumnCaption();

class PosWriter {
 public:
  /** Opens `path` + ".tmp~"; throws gnss::InputError when it cannot be created. */
  explicit PosWriter(std::string path);
  ~PosWriter();
  PosWriter(const PosWriter&) = delete;
  PosWriter& operator=(const PosWriter&) = delete;

  void writeHeader(const PosHeader& h);
  /** Writes one solution; returns false (and writes nothing) for a record with NaN/inf values. */
  bool write(const PosRecord& r);
  /** Flushes, closes and renames to the final path; throws gnss::InputError on I/O failure. */
  void commit();
  /** Closes and deletes the temporary file. */
  void discard();
  std::size_t recordsWritten() const { return records_; }
  std::size_t recordsRejected() const { return rejected_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_, tempPath_;
  std::FILE* file_ = nullptr;
  std::string line_;
  std::size_t records_ = 0, rejected_ = 0;
};

}  // namespace gss::io
