#include "sat_status_writer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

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

/** Epochs since arc `arcId` of `arcs` started at store epoch `epoch`, counted in the pass's
 *  direction (backward: from its last epoch; 0 without an arc). */
uint32_t lockCount(const std::vector<rtk::ArcInfo>& arcs, uint32_t arcId, std::size_t epoch, bool backward) {
  if (arcId == 0 || arcId > arcs.size()) return 0;
  const rtk::ArcInfo& a = arcs[arcId - 1];
  return uint32_t(backward ? a.lastEpoch - std::min<std::size_t>(epoch, a.lastEpoch) : epoch - std::min<std::size_t>(epoch, a.firstEpoch));
}

/** The columns of satellite record s, slot f that every RTK pass fills the same way. */
void setSatSlot(RtkSatLine& l, const rtk::SatelliteRecord& s, int f) {
  const rtk::SlotObservation& o = s.slot[f];
  l.sat = s.sat;
  l.az_deg = float(s.az_rad * gnss::kRadToDeg);
  l.el_deg = float(s.el_rad * gnss::kRadToDeg);
  l.frq = uint8_t(f + 1);
  l.band = rtk::bandOfSlot(s.sat.sys, f);
  if (l.band == 0) l.band = '0';
  l.slip = uint8_t(o.arcStartCause);
  l.lli = uint8_t(o.lli);
}

}  // namespace

namespace {

/** Appends the decimal digits of `v` (std::to_chars: no locale, no format parsing). */
char* appendUnsigned(char* p, uint64_t v) { return std::to_chars(p, p + 20, v).ptr; }
char* appendInt(char* p, long long v) { return std::to_chars(p, p + 20, v).ptr; }

/** Appends `v` with `decimals` (<= 6) digits after the point, rounded half away from zero: %.Nf's
 *  digits (but for exact ties) without the minus sign of a value rounding to zero. snprintf's
 *  parsing of 21 fields and its digit generation were a fifth of a forward run's time. */
char* appendFixed(char* p, double v, int decimals) {
  static constexpr double kScale[] = {1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6};
  const double scaled = std::round(v * kScale[decimals]);
  if (!(std::abs(scaled) < 9e15)) return p + std::snprintf(p, 32, "%.*e", decimals, v);  // huge or not finite: bounded
  const long long q = std::llabs((long long)scaled);
  if (scaled < 0) *p++ = '-';
  const long long unit = (long long)kScale[decimals];
  p = appendUnsigned(p, uint64_t(q / unit));
  if (decimals == 0) return p;
  *p++ = '.';
  long long frac = q % unit;
  for (long long d = unit / 10; d > 0; d /= 10) {
    *p++ = char('0' + frac / d);
    frac %= d;
  }
  return p;
}

char* appendSat(char* p, gnss::SatId s) {
  *p++ = gnss::systemLetter(s.sys);
  *p++ = char('0' + s.prn / 10 % 10);
  *p++ = char('0' + s.prn % 10);
  return p;
}

char* appendDd(char* p, const DdStatus& d) {
  p = appendFixed(p, d.residual_m, 4);
  *p++ = ',';
  p = appendFixed(p, d.sigma_m, 4);
  *p++ = ',';
  return appendInt(p, d.used);
}

}  // namespace

std::size_t formatRtkSatLine(const RtkSatLine& l, char* buf, std::size_t size) {
  // Composed in a local buffer large enough for any line, then copied (truncated to `size`).
  char line[kRtkSatLineMax];
  char* p = appendInt(line, l.time.week());
  *p++ = ',';
  p = appendFixed(p, l.time.tow_s(), 3);
  *p++ = ',';
  p = appendSat(p, l.sat);
  *p++ = ',';
  p = appendInt(p, l.used);
  *p++ = ',';
  p = appendFixed(p, l.az_deg, 4);
  *p++ = ',';
  p = appendFixed(p, l.el_deg, 4);
  *p++ = ',';
  *p++ = l.pass;
  *p++ = ',';
  p = appendInt(p, l.q);
  *p++ = ',';
  p = appendInt(p, l.frq);
  *p++ = ',';
  *p++ = l.band;
  *p++ = ',';
  if (l.hasRef) p = appendSat(p, l.ref);
  else *p++ = '-';
  *p++ = ',';
  p = appendDd(p, l.phase);
  *p++ = ',';
  p = appendDd(p, l.code);
  for (const long long v : {(long long)l.arc, (long long)l.lock, (long long)l.slip, (long long)l.lli}) {
    *p++ = ',';
    p = appendInt(p, v);
  }
  *p++ = '\n';
  if (size == 0) return 0;
  const std::size_t n = std::min(std::size_t(p - line), size - 1);
  std::memcpy(buf, line, n);
  buf[n] = 0;
  return n;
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
  char line[kRtkSatLineMax];
  for (const rtk::SatelliteRecord* s = store.begin(te.storeEpoch); s != store.end(te.storeEpoch); ++s) {
    for (int f = 0; f < store.numFrequencies && f < rtk::kMaxFreqSlots; ++f) {
      const rtk::SlotObservation& o = s->slot[f];
      if (!o.hasPhase() && !o.hasCode()) continue;
      setSatSlot(l, *s, f);
      const SlotDds dd = findSlotDds(t, te, s->sat, f);
      l.phase = dd.phase;
      l.code = dd.code;
      l.ref = dd.ref;
      l.hasRef = dd.hasRef;
      l.used = dd.phase.used == 1 || dd.code.used == 1 ? 1 : dd.phase.used == -1 || dd.code.used == -1 ? -1 : 0;
      l.arc = o.arcId;
      l.lock = lockCount(t.arcs, o.arcId, te.storeEpoch, t.backward);
      file_.write(line, formatRtkSatLine(l, line, sizeof line));
    }
  }
}

void SatStatusWriter::write(const std::vector<rtk::ArcInfo>& arcs, const graph::GssmEpochStatus& e) {
  if (e.store == nullptr) throw std::logic_error("SatStatusWriter: a graph status without its store");
  const rtk::MeasurementStore& store = *e.store;
  RtkSatLine l;
  l.time = e.epoch.time;
  l.pass = 'G';
  l.q = uint8_t(e.epoch.status);
  char line[kRtkSatLineMax];
  for (const graph::GssmSdStatus& sd : e.sds) {
    const rtk::SatelliteRecord& s = store.sats[sd.storeSat];
    const rtk::SlotObservation& o = s.slot[sd.slot];
    if (!o.hasPhase() && !o.hasCode()) continue;
    setSatSlot(l, s, sd.slot);
    l.hasRef = sd.hasRef;
    l.ref = sd.hasRef ? store.sats[sd.refStoreSat].sat : gnss::SatId{};
    l.phase = DdStatus{sd.phaseResidual_m, sd.phaseSigma_m, sd.phaseUsed};
    l.code = DdStatus{sd.codeResidual_m, sd.codeSigma_m, sd.codeUsed};
    l.used = sd.phaseUsed == 1 || sd.codeUsed == 1 ? 1 : sd.phaseUsed == -1 || sd.codeUsed == -1 ? -1 : 0;
    l.arc = sd.arc;
    l.lock = lockCount(arcs, o.arcId, e.storeEpoch, false);
    file_.write(line, formatRtkSatLine(l, line, sizeof line));
  }
}

}  // namespace gss::app
