#include "sat_status_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gss/gnss/constants.h"

namespace gss::app {

const char kRtkSatStatusHeader[] =
    "# week,tow_s,sat,used,az_deg,el_deg,pass,q,frq,band,ref,phase_res_m,phase_sigma_m,phase_used,code_res_m,"
    "code_sigma_m,code_used,arc,lock,slip,lli\n";

namespace {

constexpr char kSppHeader[] = "# week,tow_s,sat,used,az_deg,el_deg,residual_m,sigma_m\n";

/** What the DD list of one epoch says about one satellite-slot, as sat or as reference. */
struct SlotDds {
  DdStatus phase, code;
  gnss::SatId ref;
  bool hasRef = false;
};

/** Own DD: 1 accepted / -1 rejected with its residual (innovation when rejected); as reference:
 *  1 when the reference of an accepted DD of that type (a reference of rejected DDs only stays 0). */
SlotDds findSlotDds(const rtk::FilterTrajectory& t, const rtk::TrajectoryEpoch& te, gnss::SatId sat, int slot) {
  SlotDds s;
  bool isRef = false;
  for (uint32_t k = te.firstDd; k < te.firstDd + te.numDd; ++k) {
    const rtk::DdRecord& d = t.dds[k];
    if (d.doppler || d.slot != slot) continue;
    DdStatus& st = d.phase ? s.phase : s.code;
    if (d.sat == sat) {
      st.used = d.rejected ? -1 : 1;
      st.residual_m = d.rejected ? d.innovation_m : d.residual_m;
      st.sigma_m = d.sigma_m;
      if (!s.hasRef || d.phase) s.ref = d.ref;  // the phase DD's reference, else the code DD's
      s.hasRef = true;
    } else if (d.ref == sat) {
      isRef = true;
      if (!d.rejected) st.used = 1;
    }
  }
  if (isRef) {
    s.ref = sat;
    s.hasRef = true;
  }
  return s;
}

/** Epochs since arc `arcId` started in the pass's direction (0 without an arc). */
uint32_t lockCount(const rtk::FilterTrajectory& t, uint32_t arcId, uint32_t epoch) {
  if (arcId == 0 || arcId > t.arcs.size()) return 0;
  const rtk::ArcInfo& a = t.arcs[arcId - 1];
  return t.backward ? a.lastEpoch - std::min(epoch, a.lastEpoch) : epoch - std::min(epoch, a.firstEpoch);
}

}  // namespace

std::size_t formatRtkSatLine(const RtkSatLine& l, char* buf, std::size_t size) {
  char ref[8] = "-";
  if (l.hasRef) std::snprintf(ref, sizeof ref, "%c%02d", gnss::systemLetter(l.ref.sys), int(l.ref.prn));
  const int n = std::snprintf(
      buf, size, "%d,%.3f,%c%02d,%d,%.4f,%.4f,%c,%d,%d,%c,%s,%.4f,%.4f,%d,%.4f,%.4f,%d,%u,%u,%d,%d\n", l.time.week(),
      l.time.tow_s(), gnss::systemLetter(l.sat.sys), int(l.sat.prn), int(l.used), double(l.az_deg), double(l.el_deg),
      l.pass, int(l.q), int(l.frq), l.band, ref, double(l.phase.residual_m), double(l.phase.sigma_m), int(l.phase.used),
      double(l.code.residual_m), double(l.code.sigma_m), int(l.code.used), l.arc, l.lock, int(l.slip), int(l.lli));
  if (n < 0 || size == 0) return 0;
  return std::min(std::size_t(n), size - 1);
}

SatStatusWriter::SatStatusWriter(std::string path, SatStatusLayout layout) : file_(std::move(path)) {
  file_.write(layout == SatStatusLayout::Spp ? kSppHeader : kRtkSatStatusHeader);
}

void SatStatusWriter::write(const gnss::SppSolution& sol) {
  const int week = sol.time.week();
  const double tow = sol.time.tow_s();
  char line[160];
  for (const gnss::SppSatelliteResult& s : sol.satellites) {
    if (!std::isfinite(s.az_rad) || !std::isfinite(s.el_rad)) continue;
    const int used = s.excluded ? -1 : (s.used ? 1 : 0);
    const double res = std::isfinite(s.residual_m) && s.used ? s.residual_m : 0.0;
    const int n = std::snprintf(line, sizeof line, "%d,%.3f,%s,%d,%.4f,%.4f,%.4f,%.4f\n", week, tow,
                                s.sat.toString().c_str(), used, s.az_rad * gnss::kRadToDeg, s.el_rad * gnss::kRadToDeg,
                                res, s.used ? s.sigma_m : 0.0);
    file_.write(line, std::min(std::size_t(std::max(n, 0)), sizeof line - 1));
  }
}

void SatStatusWriter::write(const rtk::MeasurementStore& store, const rtk::FilterTrajectory& t,
                            const rtk::TrajectoryEpoch& te) {
  RtkSatLine l;
  l.time = te.time;
  l.pass = t.backward ? 'B' : 'F';
  l.q = uint8_t(te.status);
  char line[256];
  for (const rtk::SatelliteRecord* s = store.begin(te.storeEpoch); s != store.end(te.storeEpoch); ++s) {
    l.sat = s->sat;
    l.az_deg = float(s->az_rad * gnss::kRadToDeg);
    l.el_deg = float(s->el_rad * gnss::kRadToDeg);
    for (int f = 0; f < store.numFrequencies && f < rtk::kMaxFreqSlots; ++f) {
      const rtk::SlotObservation& o = s->slot[f];
      if (!o.hasPhase() && !o.hasCode()) continue;
      const SlotDds dd = findSlotDds(t, te, s->sat, f);
      l.phase = dd.phase;
      l.code = dd.code;
      l.ref = dd.ref;
      l.hasRef = dd.hasRef;
      l.used = dd.phase.used == 1 || dd.code.used == 1 ? 1 : dd.phase.used == -1 || dd.code.used == -1 ? -1 : 0;
      l.frq = uint8_t(f + 1);
      l.band = rtk::bandOfSlot(s->sat.sys, f);
      if (l.band == 0) l.band = '0';
      l.arc = o.arcId;
      l.lock = lockCount(t, o.arcId, te.storeEpoch);
      l.slip = uint8_t(o.arcStartCause);
      l.lli = uint8_t(o.lli);
      file_.write(line, formatRtkSatLine(l, line, sizeof line));
    }
  }
}

}  // namespace gss::app
