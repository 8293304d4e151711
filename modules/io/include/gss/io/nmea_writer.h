#pragma once
/** @file nmea_writer.h
 *  NMEA 0183 stream, three sentences per epoch in this order (CR LF line ends, checksummed):
 *    $GPRMC  UTC time and date, position, mode (R fix, F float, D dgps, A single)
 *    $GPGGA  UTC time, position, quality (4 fix, 5 float, 1 single, 2 dgps), satellites, empty HDOP,
 *            altitude = ellipsoidal height with geoid separation 0.000 (no geoid model), age
 *    $GPGST  error ellipse and sigmas of latitude, longitude and altitude [m] (range RMS empty)
 *  Times are UTC (GPST minus the leap seconds of gnss::gpsMinusUtc_s), milliseconds. No header. */
#include <string>

#include "gss/io/solution_writer.h"

namespace gss::io {

class NmeaWriter final : public TextSolutionWriter {
 public:
  explicit NmeaWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  void appendHeader(const SolutionMeta& /*meta*/, std::string& /*out*/) override {}
  bool appendRecord(const PosRecord& r, std::string& out) override;

 private:
  std::string body_;
};

}  // namespace gss::io
