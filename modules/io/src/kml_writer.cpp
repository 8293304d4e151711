#include "gss/io/kml_writer.h"

#include <cstdio>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/io/local_frame.h"

namespace gss::io {

namespace {
constexpr SolutionQuality kStyledQualities[] = {SolutionQuality::Fix,  SolutionQuality::Float,  SolutionQuality::Sbas,
                                                SolutionQuality::Dgps, SolutionQuality::Single, SolutionQuality::Ppp};

/** XML text with &, < and > escaped (file names in the description). */
std::string xmlEscaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else out += c;
  }
  return out;
}
}  // namespace

const char* kmlColour(SolutionQuality q) {
  switch (q) {
    case SolutionQuality::Fix: return "ff00ff00";
    case SolutionQuality::Float: return "ff00a5ff";
    case SolutionQuality::Sbas: return "ffff00ff";
    case SolutionQuality::Dgps: return "ffff0000";
    case SolutionQuality::Single: return "ff0000ff";
    case SolutionQuality::Ppp: return "ffffff00";
    case SolutionQuality::None: break;
  }
  return "ff808080";
}

void KmlWriter::appendHeader(const SolutionMeta& meta, std::string& out) {
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
  out += "<name>" + xmlEscaped(meta.program) + " solution</name>\n";
  out += "<description>mode " + xmlEscaped(meta.mode);
  for (const std::string& f : meta.inputFiles) out += "; " + xmlEscaped(f);
  out += "</description>\n";
  char buf[400];
  for (SolutionQuality q : kStyledQualities) {
    std::snprintf(buf, sizeof buf,
                  "<Style id=\"q%d\"><IconStyle><color>%s</color><scale>0.4</scale><Icon><href>"
                  "http://maps.google.com/mapfiles/kml/shapes/shaded_dot.png</href></Icon></IconStyle>"
                  "<LabelStyle><scale>0</scale></LabelStyle></Style>\n",
                  int(q), kmlColour(q));
    out += buf;
  }
  out += "<Style id=\"track\"><LineStyle><color>ffffffff</color><width>2</width></LineStyle></Style>\n";
  out += "<Folder>\n<name>epochs</name>\n";
}

bool KmlWriter::appendRecord(const PosRecord& r, std::string& out) {
  const gnss::Geodetic g = gnss::ecefToGeodetic(r.position_m);
  const Eigen::Matrix3d C = enuCovarianceAt(r.position_m, r.covariance_m2);
  char coord[96];
  std::snprintf(coord, sizeof coord, "%.9f,%.9f,%.4f", g.lon_rad * gnss::kRadToDeg, g.lat_rad * gnss::kRadToDeg,
                g.height_m);
  const WeekTow wt = roundedWeekTow(r.time, 3);
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "<Placemark><styleUrl>#q%d</styleUrl><TimeStamp><when>%s</when></TimeStamp><description>GPST %d "
                "%.3f, Q=%d (%s), ns=%d, sde=%.4f sdn=%.4f sdu=%.4f m, ratio=%.1f</description><Point><coordinates>%s"
                "</coordinates></Point></Placemark>\n",
                int(r.quality), utcIso8601Text(r.time, 3).text, wt.week, wt.tow_s, int(r.quality), toString(r.quality),
                r.numSatellites, sigmaOf(C(0, 0)), sigmaOf(C(1, 1)), sigmaOf(C(2, 2)), r.ratio, coord);
  out += buf;
  track_ += coord;
  track_ += '\n';
  ++trackPoints_;
  return true;
}

void KmlWriter::appendFooter(std::string& out) {
  out += "</Folder>\n";
  if (trackPoints_ >= 2)
    out += "<Placemark><name>track</name><styleUrl>#track</styleUrl><LineString><tessellate>1</tessellate><coordinates>\n" +
           track_ + "</coordinates></LineString></Placemark>\n";
  out += "</Document>\n</kml>\n";
}

}  // namespace gss::io
