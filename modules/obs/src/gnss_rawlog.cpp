#include "gss/obs/gnss_rawlog.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs_writer.h"
#include "gss/obs/CObservationGnssHeader.h"
#include "gss/obs/CObservationGnssNav.h"
#include "gss/obs/CObservationGnssRaw.h"
#include "gss/obs/rawlog_io.h"

namespace gss::obs {

using gss::gnss::InputError;

const char* sensorLabelOf(StationRole role) {
  switch (role) {
    case StationRole::Rover: return "ROVER";
    case StationRole::Base: return "BASE";
    default: return "OTHER";
  }
}

StationRole roleOfSensorLabel(const std::string& label) {
  if (label == "ROVER") return StationRole::Rover;
  if (label == "BASE") return StationRole::Base;
  return StationRole::Other;
}

// ---- typed reader -----------------------------------------------------------------------------

namespace {
void appendNavigation(const gss::gnss::NavigationData& from, gss::gnss::NavigationData& into) {
  into.kepler.insert(into.kepler.end(), from.kepler.begin(), from.kepler.end());
  into.glonass.insert(into.glonass.end(), from.glonass.begin(), from.glonass.end());
  into.timeCorrections.insert(into.timeCorrections.end(), from.timeCorrections.begin(), from.timeCorrections.end());
  // Parameters: the first object that has them wins (later files may lack them).
  auto& a = into.iono;
  const auto& b = from.iono;
  if (!a.hasGpsKlobuchar && b.hasGpsKlobuchar) a.hasGpsKlobuchar = true, a.gpsAlpha = b.gpsAlpha, a.gpsBeta = b.gpsBeta;
  if (!a.hasBeidouKlobuchar && b.hasBeidouKlobuchar) a.hasBeidouKlobuchar = true, a.bdsAlpha = b.bdsAlpha, a.bdsBeta = b.bdsBeta;
  if (!a.hasQzssKlobuchar && b.hasQzssKlobuchar) a.hasQzssKlobuchar = true, a.qzsAlpha = b.qzsAlpha, a.qzsBeta = b.qzsBeta;
  if (!a.hasGalileoNequick && b.hasGalileoNequick) a.hasGalileoNequick = true, a.galileoAi = b.galileoAi;
  if (into.leapSeconds < 0) into.leapSeconds = from.leapSeconds;
}
}  // namespace

GnssRawlogReader::GnssRawlogReader(const std::string& path)
    : reader_(std::make_unique<RawlogReader>(path)), pending_(std::make_unique<GnssRawlogEpoch>()) {
  hasPending_ = readUntilEpoch();
}

GnssRawlogReader::~GnssRawlogReader() = default;

std::size_t GnssRawlogReader::objectsRead() const { return reader_->objectsRead(); }

const gss::gnss::RinexObsHeader* GnssRawlogReader::header(const std::string& sensorLabel) const {
  const auto it = headers_.find(sensorLabel);
  return it == headers_.end() ? nullptr : &it->second;
}

bool GnssRawlogReader::readUntilEpoch() {
  while (auto object = reader_->next()) {
    if (auto* raw = dynamic_cast<CObservationGnssRaw*>(object.get())) {
      auto& p = *pending_;
      p.sensorLabel = raw->sensorLabel;
      p.role = roleOfSensorLabel(raw->sensorLabel);
      p.epoch = std::move(raw->epoch);
      p.hasApproxPosition = raw->hasApproxPosition;
      p.approxPosition_m = raw->approxPosition_m;
      p.antennaDeltaHen_m = raw->antennaDeltaHen();
      return true;
    }
    if (auto* head = dynamic_cast<CObservationGnssHeader*>(object.get())) {
      headers_[head->sensorLabel] = std::move(head->header);
    } else if (auto* nav = dynamic_cast<CObservationGnssNav*>(object.get())) {
      appendNavigation(nav->nav, nav_);
    } else {
      ++skipped_;
    }
  }
  return false;
}

bool GnssRawlogReader::next(GnssRawlogEpoch& out) {
  if (!hasPending_) return false;
  std::swap(out, *pending_);
  ++epochsRead_;
  hasPending_ = readUntilEpoch();
  return true;
}

// ---- RINEX -> rawlog --------------------------------------------------------------------------

namespace {

/** One RINEX input stream with its current epoch (the only one in memory). */
struct StationStream {
  std::unique_ptr<gss::gnss::RinexObsReader> reader;
  std::string label;
  CObservationGnssRaw obs;  // reused for every epoch of the stream
  bool hasEpoch = false;
  std::size_t epochs = 0;

  StationStream(const std::string& path, const char* sensorLabel)
      : reader(std::make_unique<gss::gnss::RinexObsReader>(path)), label(sensorLabel) {
    obs.sensorLabel = label;
    advance();
  }
  void advance() { hasEpoch = reader->next(obs.epoch); }
};

/** The header fields that a header event (flags 2-5) may change and that the epochs carry. */
bool sameStation(const gss::gnss::RinexObsHeader& a, const gss::gnss::RinexObsHeader& b) {
  return a.hasApproxPosition == b.hasApproxPosition && a.approxPosition_m == b.approxPosition_m &&
         a.antennaDeltaHen_m == b.antennaDeltaHen_m && a.markerName == b.markerName && a.antennaType == b.antennaType &&
         a.receiverType == b.receiverType;
}

void writeHeader(RawlogWriter& out, const StationStream& s, mrpt::system::TTimeStamp t) {
  CObservationGnssHeader h;
  h.sensorLabel = s.label;
  h.timestamp = t;
  h.header = s.reader->header();
  h.header.lines.clear();
  out.write(h);
}

void appendWarnings(const std::string& who, const gss::gnss::WarningCounter& w, std::string& into) {
  if (w.total() == 0) return;
  const std::string text = w.summary();
  for (std::size_t a = 0; a < text.size();) {
    const auto b = text.find('\n', a);
    into += who + ": " + text.substr(a, b - a) + "\n";
    a = b == std::string::npos ? text.size() : b + 1;
  }
}

}  // namespace

ConvertSummary convertRinexToRawlog(const std::string& roverPath, const std::string& basePath,
                                    const std::vector<std::string>& navPaths, const std::string& outPath) {
  registerGssObsClasses();
  ConvertSummary sum;
  CObservationGnssNav navObs;
  navObs.sensorLabel = "NAV";
  for (const auto& p : navPaths) gss::gnss::readRinexNav(p, navObs.nav);

  std::vector<std::unique_ptr<StationStream>> stations;
  stations.push_back(std::make_unique<StationStream>(roverPath, "ROVER"));
  if (!basePath.empty()) stations.push_back(std::make_unique<StationStream>(basePath, "BASE"));

  std::optional<gss::gnss::GpsTime> first;
  for (const auto& s : stations)
    if (s->hasEpoch && (!first || s->obs.epoch.time < *first)) first = s->obs.epoch.time;
  const auto t0 = first ? gpstToMrptTimestamp(*first) : mrpt::Clock::now();

  RawlogWriter out(outPath);
  std::vector<gss::gnss::RinexObsHeader> written;
  for (const auto& s : stations) {
    writeHeader(out, *s, t0);
    written.push_back(s->reader->header());
  }
  if (!navObs.nav.kepler.empty() || !navObs.nav.glonass.empty()) {
    navObs.timestamp = t0;
    out.write(navObs);
  }

  for (;;) {
    // The stream whose epoch comes first (the rover at equal times): time order, one epoch each.
    StationStream* next = nullptr;
    std::size_t index = 0;
    for (std::size_t i = 0; i < stations.size(); ++i) {
      auto* s = stations[i].get();
      if (s->hasEpoch && (!next || s->obs.epoch.time < next->obs.epoch.time)) next = s, index = i;
    }
    if (!next) break;
    const auto& header = next->reader->header();
    if (!sameStation(header, written[index])) {  // a header event changed the station
      writeHeader(out, *next, gpstToMrptTimestamp(next->obs.epoch.time));
      written[index] = header;
    }
    auto& o = next->obs;
    o.timestamp = gpstToMrptTimestamp(o.epoch.time);
    o.hasApproxPosition = header.hasApproxPosition;
    o.approxPosition_m = header.approxPosition_m;
    o.setAntennaDeltaHen(header.antennaDeltaHen_m);
    out.write(o);
    ++next->epochs;
    next->advance();
  }
  out.close();

  sum.roverEpochs = stations[0]->epochs;
  if (stations.size() > 1) sum.baseEpochs = stations[1]->epochs;
  sum.keplerEphemerides = navObs.nav.kepler.size();
  sum.glonassEphemerides = navObs.nav.glonass.size();
  sum.objects = out.objectsWritten();
  for (const auto& s : stations) appendWarnings(s->reader->fileName(), s->reader->warnings(), sum.warnings);
  appendWarnings("navigation", navObs.nav.warnings, sum.warnings);
  return sum;
}

// ---- rawlog -> RINEX --------------------------------------------------------------------------

namespace {
std::string fileNameForLabel(const std::string& label) {
  std::string name;
  for (char c : label) name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? char(std::tolower(c)) : '_';
  return (name.empty() ? std::string("station") : name) + ".obs";
}
}  // namespace

std::vector<std::string> convertRawlogToRinex(const std::string& rawlogPath, const std::string& outDir,
                                              ConvertSummary* summary) {
  GnssRawlogReader in(rawlogPath);
  std::error_code ec;
  std::filesystem::create_directories(outDir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + outDir + ": " + ec.message());

  std::map<std::string, std::unique_ptr<gss::gnss::RinexObsWriter>> writers;
  std::vector<std::string> paths;
  ConvertSummary sum;
  GnssRawlogEpoch e;
  while (in.next(e)) {
    auto it = writers.find(e.sensorLabel);
    if (it == writers.end()) {
      const auto* header = in.header(e.sensorLabel);
      if (!header)
        throw InputError(rawlogPath, 0,
                         "epoch of station '" + e.sensorLabel + "' (object " + std::to_string(in.objectsRead()) +
                             ") before any CObservationGnssHeader of that station: cannot write its RINEX header");
      const std::string path = (std::filesystem::path(outDir) / fileNameForLabel(e.sensorLabel)).string();
      it = writers.emplace(e.sensorLabel, std::make_unique<gss::gnss::RinexObsWriter>(path, *header)).first;
      paths.push_back(path);
    }
    it->second->write(e.epoch);
    if (e.role == StationRole::Rover) ++sum.roverEpochs;
    if (e.role == StationRole::Base) ++sum.baseEpochs;
  }
  for (auto& [label, w] : writers) {
    w->close();
    sum.valuesDropped += w->valuesDropped();
  }
  sum.objects = in.objectsRead();
  sum.keplerEphemerides = in.navigation().kepler.size();
  sum.glonassEphemerides = in.navigation().glonass.size();
  if (summary) *summary = std::move(sum);
  return paths;
}

}  // namespace gss::obs
