#include "gss/io/nmea_writer.h"

#include "gss/gnss/geodesy.h"
#include "gss/io/local_frame.h"
#include "gss/io/nmea.h"

namespace gss::io {

bool NmeaWriter::appendRecord(const PosRecord& r, std::string& out) {
  if (nmea::ggaQuality(r.quality) == 0) return false;  // Q none: GGA would call the position invalid
  const gnss::Geodetic g = gnss::ecefToGeodetic(r.position_m);
  const gnss::CalendarTime utc = utcCalendar(r.time, 3);
  nmea::rmcBody(r, g, utc, body_);
  nmea::appendSentence(body_, out);
  nmea::ggaBody(r, g, utc, body_);
  nmea::appendSentence(body_, out);
  nmea::gstBody(utc, enuCovarianceAt(r.position_m, r.covariance_m2), body_);
  nmea::appendSentence(body_, out);
  return true;
}

}  // namespace gss::io
