#pragma once
/** @file sat_status_writer.h
 *  Per-epoch, per-satellite status of a solution (`--sat-status FILE`, doc/formats.md), CSV. Both
 *  layouts start with the same six columns, week,tow_s,sat,used,az_deg,el_deg:
 *  - SPP, one line per satellite the estimator was offered:
 *      week,tow_s,sat,used,az_deg,el_deg,residual_m,sigma_m
 *    (week/tow of the receiver time tag; residual = measured - modelled code at the solution),
 *    `used` 1 (in the solution), 0 (masked/unusable) or -1 (excluded by RAIM);
 *  - RTK (forward, backward, fbkf; gss), one line per satellite and frequency slot of every filter
 *    epoch (gss: every solved position), with the double differences (DD) the filter formed, or the
 *    graph's post-fit SD residuals (RTKLIB's .pos.stat $SAT lines):
 *      week,tow_s,sat,used,az_deg,el_deg,pass,q,frq,band,ref,phase_res_m,phase_sigma_m,phase_used,
 *      code_res_m,code_sigma_m,code_used,arc,lock,slip,lli
 *  Lines are written as the estimator produces them (nothing is held for the whole file), under a
 *  temporary name renamed by publish(): a failed run leaves no file. */
#include <cstddef>
#include <cstdint>
#include <string>

#include "gss/gnss/satellite.h"
#include "gss/gnss/spp.h"
#include "gss/gnss/time.h"
#include "gss/graph/gssm_solver.h"
#include "gss/io/staged_file.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"

namespace gss::app {

enum class SatStatusLayout : uint8_t { Spp, Rtk };

/** One DD of an RTK line: `used` 1 in the update, -1 rejected (residual = pre-fit innovation),
 *  0 none (residual and sigma 0). On the reference satellite's line: 1 when it is the reference
 *  of an accepted DD of this type, residual 0. */
struct DdStatus {
  float residual_m = 0, sigma_m = 0;
  int8_t used = 0;
};

/** One line of the RTK layout: one satellite and frequency slot at one epoch of one pass. */
struct RtkSatLine {
  gnss::GpsTime time;  ///< solution time, as the .pos
  gnss::SatId sat;
  gnss::SatId ref;     ///< DD reference satellite (== sat on the reference's own line)
  bool hasRef = false; ///< false: no DD of this satellite-slot (ref written "-")
  int8_t used = 0;     ///< 1 a DD in the update, -1 all its DDs rejected, 0 none
  float az_deg = 0, el_deg = 0;
  char pass = 'F';     ///< 'F' forward, 'B' backward, 'G' the graph (gss)
  uint8_t q = 0;       ///< the pass's epoch status: 1 fixed, 2 float, 0 none
  uint8_t frq = 1;     ///< frequency slot + 1 (RTKLIB's frq)
  char band = '0';     ///< RINEX band digit of the slot
  DdStatus phase, code;
  uint32_t arc = 0;    ///< ambiguity arc id (0: no usable phase)
  uint32_t lock = 0;   ///< epochs since the arc started, in the pass's direction
  uint8_t slip = 0;    ///< rtk::SlipCause bits when this epoch starts the arc
  uint8_t lli = 0;     ///< rover | base LLI bit 0
};

/** The RTK layout's header line (with '\n'). */
extern const char kRtkSatStatusHeader[];
/** Longest RTK line (with '\n' and the terminating 0). */
constexpr std::size_t kRtkSatLineMax = 256;
/** Formats `l` as one CSV line with '\n' into `buf` (0-terminated); returns its length (< size,
 *  truncated if not). Fixed decimals as %.3f (tow), %.4f (angles, metres), no "-0.0000". */
std::size_t formatRtkSatLine(const RtkSatLine& l, char* buf, std::size_t size);

class SatStatusWriter {
 public:
  SatStatusWriter(std::string path, SatStatusLayout layout);  ///< throws gnss::InputError
  SatStatusWriter(const SatStatusWriter&) = delete;
  SatStatusWriter& operator=(const SatStatusWriter&) = delete;

  void write(const gnss::SppSolution& sol);
  /** The RTK lines of filter epoch `te` (just appended to `t`, its DDs present): every satellite
   *  and slot of its store epoch with phase or code. */
  void write(const rtk::MeasurementStore& store, const rtk::FilterTrajectory& t, const rtk::TrajectoryEpoch& te);
  /** The RTK lines of a position the graph solved (`--mode gss` / `gss-window`, pass 'G'): every
   *  satellite and slot with phase or code of e.store's records; DD columns from its groups
   *  (graph::GssmSdStatus); lock from the session's `arcs`. */
  void write(const std::vector<rtk::ArcInfo>& arcs, const graph::GssmEpochStatus& e);
  /** Flushes and closes the temporary file (throws gnss::InputError on a write error). */
  void finish() { file_.finish(); }
  /** Renames it to the final name. */
  void publish() { file_.publish(); }
  void commit() {
    finish();
    publish();
  }

 private:
  io::StagedFile file_;
};

}  // namespace gss::app
