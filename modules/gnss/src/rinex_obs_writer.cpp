#include "gss/gnss/rinex_obs_writer.h"

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "rinex_obs_layout.h"

namespace gss::gnss {

namespace {

constexpr double kTenMillion = 1e7;

/** Calendar fields with whole seconds plus the fraction as 7 decimal digits (F11.7/F13.7), rounded
 *  once on the instant so that 59.99999999 s carries into the next minute. */
struct TimeTag {
  CalendarTime whole;
  long long fraction7 = 0;
};

TimeTag timeTag(const GpsTime& t) {
  const long long n = std::llround(t.fraction() * kTenMillion);
  const GpsTime rounded = GpsTime::fromSeconds(t.wholeSeconds(), double(n) / kTenMillion);
  TimeTag tag;
  tag.whole = GpsTime::fromSeconds(rounded.wholeSeconds()).toCalendar();
  tag.fraction7 = std::llround(rounded.fraction() * kTenMillion);
  return tag;
}

/** A calendar tag in time system `ts` to GPST, keeping the fraction of the seconds exact. */
GpsTime calendarToGpst(const CalendarTime& c, TimeSystem ts) {
  CalendarTime whole = c;
  whole.second = std::floor(c.second);
  const GpsTime t = toGpst(whole, ts);
  return GpsTime::fromSeconds(t.wholeSeconds(), t.fraction() + (c.second - whole.second));
}

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
  char buf[256];
  va_list ap;
  va_start(ap, format);
  const int n = std::vsnprintf(buf, sizeof buf, format, ap);
  va_end(ap);
  return std::string(buf, n < 0 ? 0 : std::min<std::size_t>(std::size_t(n), sizeof buf - 1));
}

std::string padded(const std::string& s, std::size_t width) {
  std::string r = s.substr(0, width);
  r.resize(width, ' ');
  return r;
}

std::string nowUtc() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d %H%M%S UTC", &tm);
  return buf;
}

double valueOf(const SignalObservation& o, char kind) {
  switch (kind) {
    case 'C': return o.pseudorange_m;
    case 'L': return o.carrierPhase_cyc;
    case 'D': return o.doppler_Hz;
    case 'S': return o.cn0_dBHz;
    default: return kNoValue;
  }
}

char digit(uint8_t v) { return v == 0 ? ' ' : char('0' + v % 10); }

}  // namespace

RinexObsWriter::RinexObsWriter(const std::string& path, const RinexObsHeader& header)
    : path_(path), tmpPath_(path + ".tmp"), header_(header) {
  file_ = std::fopen(tmpPath_.c_str(), "wb");
  if (!file_) throw std::runtime_error(tmpPath_ + ": cannot create: " + std::strerror(errno));
  for (int s = 0; s < kNumSystems; ++s)
    for (const std::string& t : header_.obsTypes[std::size_t(s)])
      if (rinex::isSignalObsType(t)) types_[s].push_back(t);
}

RinexObsWriter::~RinexObsWriter() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmpPath_.c_str());
  }
}

void RinexObsWriter::flushBuffer() {
  if (buf_.empty()) return;
  if (std::fwrite(buf_.data(), 1, buf_.size(), file_) != buf_.size())
    throw std::runtime_error(tmpPath_ + ": write error: " + std::strerror(errno));
  buf_.clear();
}

void RinexObsWriter::headerLine(const std::string& content, const char* label) {
  buf_ += padded(content, 60);
  buf_ += padded(label, 20);
  buf_ += '\n';
}

void RinexObsWriter::writeHeader(const ObservationEpoch* firstEpoch) {
  const RinexObsHeader& h = header_;
  const char sys = h.satelliteSystem == ' ' ? 'G' : h.satelliteSystem;
  headerLine(fmt("%9.2f%11s%-20s%c", 3.04, "", "OBSERVATION DATA", sys), "RINEX VERSION / TYPE");
  headerLine(padded(h.programName.empty() ? "gssrtk" : h.programName, 20) + padded(h.runBy, 20) +
                 padded(h.date.empty() ? nowUtc() : h.date, 20),
             "PGM / RUN BY / DATE");
  for (const std::string& c : h.comments) headerLine(c, "COMMENT");
  headerLine(h.markerName, "MARKER NAME");
  if (!h.markerNumber.empty()) headerLine(h.markerNumber, "MARKER NUMBER");
  if (!h.markerType.empty()) headerLine(h.markerType, "MARKER TYPE");
  headerLine(padded(h.observer, 20) + padded(h.agency, 40), "OBSERVER / AGENCY");
  headerLine(padded(h.receiverNumber, 20) + padded(h.receiverType, 20) + padded(h.receiverVersion, 20), "REC # / TYPE / VERS");
  headerLine(padded(h.antennaNumber, 20) + padded(h.antennaType, 20), "ANT # / TYPE");
  if (h.hasApproxPosition)
    headerLine(fmt("%14.4f%14.4f%14.4f", h.approxPosition_m.x(), h.approxPosition_m.y(), h.approxPosition_m.z()),
               "APPROX POSITION XYZ");
  headerLine(fmt("%14.4f%14.4f%14.4f", h.antennaDeltaHen_m.x(), h.antennaDeltaHen_m.y(), h.antennaDeltaHen_m.z()),
             "ANTENNA: DELTA H/E/N");
  for (int s = 0; s < kNumSystems; ++s) {  // A1,2X,I3,13(1X,A3); continuation 6X,13(1X,A3)
    const auto& types = types_[s];
    if (types.empty()) continue;
    std::string content = fmt("%c  %3d", systemLetter(GnssSystem(s)), int(types.size()));
    for (std::size_t i = 0; i < types.size(); ++i) {
      if (i > 0 && i % 13 == 0) {
        headerLine(content, "SYS / # / OBS TYPES");
        content = "      ";
      }
      content += " " + types[i];
    }
    headerLine(content, "SYS / # / OBS TYPES");
  }
  if (!h.signalStrengthUnit.empty()) headerLine(h.signalStrengthUnit, "SIGNAL STRENGTH UNIT");
  if (h.interval_s > 0.0) headerLine(fmt("%10.3f", h.interval_s), "INTERVAL");
  if (h.hasTimeOfFirstObs || firstEpoch) {
    const GpsTime first = h.hasTimeOfFirstObs ? calendarToGpst(h.timeOfFirstObs, h.timeSystem) : firstEpoch->time;
    const TimeTag t = timeTag(first);
    headerLine(fmt("%6d%6d%6d%6d%6d%5d.%07lld     GPS", t.whole.year, t.whole.month, t.whole.day, t.whole.hour,
                   t.whole.minute, int(t.whole.second), t.fraction7),
               "TIME OF FIRST OBS");
  }
  for (const PhaseShift& ps : h.phaseShifts) {  // A1,1X,A3,1X,F8.5,2X,I2.2,10(1X,A3); continuation 18X
    std::string content = fmt("%c %-3s %8.5f", systemLetter(ps.sys), ps.obsType.c_str(), ps.shift_cyc);
    if (!ps.sats.empty()) content += fmt("  %02d", int(ps.sats.size()));
    for (std::size_t i = 0; i < ps.sats.size(); ++i) {
      if (i > 0 && i % 10 == 0) {
        headerLine(content, "SYS / PHASE SHIFT");
        content = std::string(18, ' ');
      }
      content += " " + ps.sats[i].toString();
    }
    headerLine(content, "SYS / PHASE SHIFT");
  }
  const bool hasGlonass = !types_[int(GnssSystem::GLONASS)].empty();
  if (hasGlonass || !h.glonassChannels.empty()) {  // I3,1X,8(A3,1X,I2,1X); continuation 4X
    std::string content = fmt("%3d ", int(h.glonassChannels.size()));
    int i = 0;
    for (const auto& [sat, k] : h.glonassChannels) {
      if (i > 0 && i % 8 == 0) {
        headerLine(content, "GLONASS SLOT / FRQ #");
        content = "    ";
      }
      content += fmt("%s %2d ", sat.toString().c_str(), k);
      ++i;
    }
    headerLine(content, "GLONASS SLOT / FRQ #");
    // Code-phase biases are not kept in the header struct; copy the source's record when it had one.
    std::string bis;
    if (h.version >= 3.0)
      for (const std::string& l : h.lines)
        if (l.size() > 60 && l.compare(60, 19, "GLONASS COD/PHS/BIS") == 0) bis = l.substr(0, 60);
    headerLine(bis, "GLONASS COD/PHS/BIS");
  }
  if (h.leapSeconds >= 0) headerLine(fmt("%6d", h.leapSeconds), "LEAP SECONDS");
  headerLine("", "END OF HEADER");
  headerWritten_ = true;
}

void RinexObsWriter::writeSatellite(const ObservationEpoch& epoch, const SatelliteObservation& sat) {
  const auto& types = types_[int(sat.sat.sys)];
  buf_ += sat.sat.toString();
  for (const std::string& t : types) {
    const SignalObservation* o = epoch.find(sat, SignalCode{t[1], t[2]});
    const double v = o ? valueOf(*o, t[0]) : kNoValue;
    if (!hasValue(v) || !(v < 9999999999.9995 && v > -999999999.9995)) {  // F14.3 range
      if (hasValue(v)) ++valuesDropped_;
      buf_.append(16, ' ');
      continue;
    }
    char field[32];
    std::snprintf(field, sizeof field, "%14.3f", v);
    buf_ += field;
    buf_ += t[0] == 'L' ? digit(o->lli) : ' ';
    buf_ += digit(o->ssi);
  }
  while (!buf_.empty() && buf_.back() == ' ') buf_.pop_back();
  buf_ += '\n';
  // Values of signals the header has no type for are lost: count them.
  for (const SignalObservation* o = epoch.begin(sat); o != epoch.end(sat); ++o)
    for (char kind : {'C', 'L', 'D', 'S'}) {
      if (!hasValue(valueOf(*o, kind))) continue;
      bool listed = false;
      for (const std::string& t : types) listed = listed || (t[0] == kind && SignalCode{t[1], t[2]} == o->code);
      if (!listed) ++valuesDropped_;
    }
}

void RinexObsWriter::write(const ObservationEpoch& epoch) {
  if (!file_) throw std::runtime_error(path_ + ": write after close");
  if (!headerWritten_) writeHeader(&epoch);
  int count = 0;
  for (const auto& s : epoch.satellites) count += types_[int(s.sat.sys)].empty() ? 0 : 1;
  // '>',1X,I4,4(1X,I2.2),F11.7,2X,I1,I3,6X,F15.12
  const TimeTag t = timeTag(epoch.time);
  buf_ += fmt("> %04d %02d %02d %02d %02d%3d.%07lld  %d%3d", t.whole.year, t.whole.month, t.whole.day, t.whole.hour,
              t.whole.minute, int(t.whole.second), t.fraction7, int(epoch.flag), count);
  if (hasValue(epoch.receiverClockOffset_s) && epoch.receiverClockOffset_s > -10.0 &&
      epoch.receiverClockOffset_s < 100.0)
    buf_ += fmt("      %15.12f", epoch.receiverClockOffset_s);
  buf_ += '\n';
  for (const auto& s : epoch.satellites)
    if (!types_[int(s.sat.sys)].empty()) writeSatellite(epoch, s);
  ++epochsWritten_;
  if (buf_.size() > (1u << 16)) flushBuffer();
}

void RinexObsWriter::close() {
  if (!file_) return;
  if (!headerWritten_) writeHeader(nullptr);
  flushBuffer();
  const bool ok = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) {
    std::remove(tmpPath_.c_str());
    throw std::runtime_error(tmpPath_ + ": write error: " + std::strerror(errno));
  }
  if (std::rename(tmpPath_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(tmpPath_ + ": cannot rename to " + path_ + ": " + std::strerror(errno));
}

}  // namespace gss::gnss
