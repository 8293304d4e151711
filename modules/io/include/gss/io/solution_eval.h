#pragma once
/** @file solution_eval.h
 *  Evaluation of a solution (.pos file) against truth: readers for RTKLIB-format .pos files (ours
 *  and rnx2rtkp's) and for truth (a static point or a time series), per-epoch ENU errors in the
 *  local frame at the truth, and the statistics a benchmark reports (fix rate, availability,
 *  horizontal / vertical / 3-D RMS, median, 95th percentile and maximum for all, fixed-only and
 *  float-only epochs, wrong fixes). Used by `gssrtk demo`, tests/bench/bench_eval and `gssrtk eval`.
 *
 *  Reference epochs: the instants k * interval (k integer, GPST seconds since 1980) at which truth
 *  exists: inside the truth samples and not across a gap longer than maxGap_s for a time series;
 *  from the first to the last solution epoch (or EvalSettings::spanStart/spanEnd) for a static
 *  point. fix rate = fixed reference epochs / reference epochs, availability = reference epochs with
 *  a solution / reference epochs. Percentiles are nearest-rank: the value at sorted index
 *  ceil(p n) - 1 (so the median of 4 values is the 2nd smallest). */
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/line_reader.h"
#include "gss/gnss/time.h"

namespace gss::io {

/** One solution epoch read from a .pos file. */
struct SolutionEpoch {
  gnss::GpsTime time;                                 ///< GPST
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< ECEF
  int quality = 0;                                    ///< RTKLIB Q: 1 fix, 2 float, ..., 5 single
  int numSatellites = 0;
  double ratio = 0.0;  ///< ambiguity ratio test value (the .pos `ratio` column; 0 when absent)
};

/** Reads an RTKLIB-format .pos file. Rows: `week tow` or `yyyy/mm/dd hh:mm:ss.sss`; the time system
 *  (GPST, UTC or JST) and the position columns (`x-ecef(m)` ... or `latitude(deg) longitude(deg)
 *  height(m)`) come from the `%  GPST ...` caption line (default without caption: GPST, ECEF).
 *  Throws gnss::InputError "file:line: problem" for anything unreadable. */
std::vector<SolutionEpoch> readPosFile(const std::string& path);
std::vector<SolutionEpoch> readPos(gnss::LineReader& in);

/** Truth: a static ECEF point or a time series, linearly interpolated. */
class TruthTrajectory {
 public:
  static constexpr double kDefaultMaxGap_s = 1.5;  ///< a missing 1 Hz sample is not bridged

  static TruthTrajectory fromPoint(const Eigen::Vector3d& ecef_m);
  /** A file with one `x y z` line (static; blanks or commas) or CSV rows `gps_week,tow_s,x,y,z`
   *  with strictly increasing times. `#` comments and a first caption line of words are skipped. */
  static TruthTrajectory fromFile(const std::string& path, double maxGap_s = kDefaultMaxGap_s);
  static TruthTrajectory fromLines(gnss::LineReader& in, double maxGap_s = kDefaultMaxGap_s);
  /** A time series from (GPST, ECEF) samples in strictly increasing time order (e.g. NMEA GGA
   *  fixes); throws gnss::InputError(source, 0, problem) when empty, unordered or off the Earth. */
  static TruthTrajectory fromSeries(const std::vector<std::pair<gnss::GpsTime, Eigen::Vector3d>>& samples,
                                    const std::string& source, double maxGap_s = kDefaultMaxGap_s);

  bool isStatic() const { return static_; }
  std::size_t size() const { return samples_.size(); }
  /** Truth at `t`: false outside the samples (1 ms tolerance at the ends) or inside a gap. */
  bool positionAt(const gnss::GpsTime& t, Eigen::Vector3d& ecef_m) const;
  /** Number of instants k * interval_s in [from, to] at which positionAt succeeds (time series). */
  std::size_t countGridEpochs(double interval_s, const gnss::GpsTime& from, const gnss::GpsTime& to) const;
  /** Median step between samples [s] (0 for a static point or a single sample). */
  double medianStep_s() const;
  gnss::GpsTime firstTime() const;
  gnss::GpsTime lastTime() const;

 private:
  struct Sample {
    gnss::GpsTime time;
    Eigen::Vector3d position_m;
  };
  std::vector<Sample> samples_;
  bool static_ = false;
  double maxGap_s_ = kDefaultMaxGap_s;
};

struct EvalSettings {
  double wrongFixThreshold_m = 0.10;  ///< a fixed epoch with a 3-D error above this is a wrong fix
  double interval_s = 0.0;            ///< reference grid; 0: the solution's median epoch step
  std::optional<gnss::GpsTime> spanStart, spanEnd;  ///< limit the reference span (static truth: set it)
};

/** Error of one epoch: solution minus truth in the local east/north/up frame at the truth. */
struct EpochError {
  gnss::GpsTime time;
  int quality = 0;
  Eigen::Vector3d enu_m = Eigen::Vector3d::Zero();
};

/** Order statistics of one error magnitude; all zero when count == 0 (never NaN). */
struct ErrorStats {
  std::size_t count = 0;
  double rms_m = 0, median_m = 0, p95_m = 0, max_m = 0;
};

/** Statistics of one class of epochs: horizontal sqrt(e^2+n^2), vertical |u|, 3-D. */
struct ClassStats {
  std::size_t epochs = 0;
  ErrorStats horizontal, vertical, spatial;
};

struct SolutionStats {
  double interval_s = 0;               ///< reference grid step used
  std::size_t referenceEpochs = 0;     ///< grid instants with truth in the span
  std::size_t solutionEpochs = 0;      ///< rows in the solution
  std::size_t evaluatedEpochs = 0;     ///< rows with truth (and inside the span)
  std::size_t epochsWithSolution = 0;  ///< reference instants with at least one solution
  std::size_t fixedEpochs = 0;         ///< reference instants whose solution is fixed (Q=1)
  std::size_t wrongFixes = 0;          ///< fixed rows with a 3-D error > wrongFixThreshold_m
  ClassStats all, fixed, floating;     ///< floating: Q=2 rows only
  double fixRate() const { return referenceEpochs ? double(fixedEpochs) / double(referenceEpochs) : 0.0; }
  double availability() const {
    return referenceEpochs ? double(epochsWithSolution) / double(referenceEpochs) : 0.0;
  }
};

/** Compares solutions with one truth. */
class SolutionEvaluator {
 public:
  explicit SolutionEvaluator(const TruthTrajectory& truth, EvalSettings settings = {});
  /** Statistics of `solution` (any order); per-epoch errors into `perEpoch` when given (time order). */
  SolutionStats evaluate(const std::vector<SolutionEpoch>& solution, std::vector<EpochError>* perEpoch = nullptr) const;

 private:
  const TruthTrajectory& truth_;
  EvalSettings settings_;
};

/** Nearest-rank statistics of non-negative magnitudes (the vector is sorted in place). */
ErrorStats errorStats(std::vector<double>& magnitudes_m);

/** `value` with `decimals` digits, or "-" when `valid` is false or the value is not finite: tables
 *  never show NaN. */
std::string formatOrDash(double value, int decimals, bool valid = true);

}  // namespace gss::io
