#include "gss/io/solution_format.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "gss/io/csv_solution_writer.h"
#include "gss/io/geojson_writer.h"
#include "gss/io/kml_writer.h"
#include "gss/io/nmea_writer.h"
#include "gss/io/pos_llh_writer.h"
#include "gss/io/pos_writer.h"
#include "gss/io/tum_writer.h"

namespace gss::io {

namespace {
constexpr SolutionFormat kAll[] = {SolutionFormat::PosXyz, SolutionFormat::PosLlh,  SolutionFormat::Csv,
                                   SolutionFormat::Tum,    SolutionFormat::Kml,     SolutionFormat::GeoJson,
                                   SolutionFormat::Nmea,   SolutionFormat::Rawlog,  SolutionFormat::Pose3d};

struct SuffixRule {
  const char* suffix;
  SolutionFormat format;
};
// Longer suffixes first: ".llh.pos" before ".pos", ".pose3d.txt" before anything shorter.
constexpr SuffixRule kSuffixes[] = {
    {".pose3d.txt", SolutionFormat::Pose3d}, {".llh.pos", SolutionFormat::PosLlh}, {".geojson", SolutionFormat::GeoJson},
    {".pose3d", SolutionFormat::Pose3d},     {".rawlog", SolutionFormat::Rawlog},  {".nmea", SolutionFormat::Nmea},
    {".pos", SolutionFormat::PosXyz},        {".llh", SolutionFormat::PosLlh},     {".csv", SolutionFormat::Csv},
    {".tum", SolutionFormat::Tum},           {".kml", SolutionFormat::Kml},        {".nma", SolutionFormat::Nmea},
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}
}  // namespace

const char* toString(SolutionFormat f) {
  switch (f) {
    case SolutionFormat::PosXyz: return "pos";
    case SolutionFormat::PosLlh: return "llh";
    case SolutionFormat::Csv: return "csv";
    case SolutionFormat::Tum: return "tum";
    case SolutionFormat::Kml: return "kml";
    case SolutionFormat::GeoJson: return "geojson";
    case SolutionFormat::Nmea: return "nmea";
    case SolutionFormat::Rawlog: return "rawlog";
    case SolutionFormat::Pose3d: return "pose3d";
  }
  return "?";
}

std::optional<SolutionFormat> solutionFormatFromName(const std::string& name) {
  const std::string n = lower(name);
  if (n == "xyz") return SolutionFormat::PosXyz;
  for (SolutionFormat f : kAll)
    if (n == toString(f)) return f;
  return std::nullopt;
}

std::optional<SolutionFormat> solutionFormatFromPath(const std::string& path) {
  const std::string p = lower(path);
  for (const SuffixRule& r : kSuffixes) {
    const std::string s = r.suffix;
    if (p.size() > s.size() && p.compare(p.size() - s.size(), s.size(), s) == 0 && p[p.size() - s.size() - 1] != '/')
      return r.format;
  }
  return std::nullopt;
}

std::string solutionFormatNames() {
  std::string s;
  for (SolutionFormat f : kAll) s += std::string(s.empty() ? "" : ", ") + toString(f);
  return s;
}

bool needsMrpt(SolutionFormat f) { return f == SolutionFormat::Rawlog || f == SolutionFormat::Pose3d; }

std::unique_ptr<SolutionWriter> makeSolutionWriter(SolutionFormat f, const std::string& path) {
  switch (f) {
    case SolutionFormat::PosXyz: return std::make_unique<PosWriter>(path);
    case SolutionFormat::PosLlh: return std::make_unique<PosLlhWriter>(path);
    case SolutionFormat::Csv: return std::make_unique<CsvSolutionWriter>(path);
    case SolutionFormat::Tum: return std::make_unique<TumWriter>(path);
    case SolutionFormat::Kml: return std::make_unique<KmlWriter>(path);
    case SolutionFormat::GeoJson: return std::make_unique<GeoJsonWriter>(path);
    case SolutionFormat::Nmea: return std::make_unique<NmeaWriter>(path);
    case SolutionFormat::Rawlog:
    case SolutionFormat::Pose3d: break;
  }
  throw std::invalid_argument(std::string("format ") + toString(f) + " is written by the MRPT plugin");
}

}  // namespace gss::io
