#pragma once
/** @file kml_writer.h
 *  KML 2.2 for Google Earth: one Placemark per epoch (a Point with its UTC TimeStamp, styled by the
 *  quality flag) in a Folder "epochs", then the whole track as one LineString Placemark (from two
 *  epochs on). Point colours (KML aabbggrr): fix green ff00ff00, float orange ff00a5ff, sbas
 *  magenta ffff00ff, dgps blue ffff0000, single red ff0000ff, ppp cyan ffffff00. Coordinates are
 *  "lon,lat,h" (degrees WGS-84, ellipsoidal height); no altitudeMode is set, so Google Earth
 *  clamps the points to the ground (its absolute altitudes would be above the geoid). */
#include <string>

#include "gss/io/solution_writer.h"

namespace gss::io {

/** KML colour (aabbggrr) of a quality flag. */
const char* kmlColour(SolutionQuality q);

class KmlWriter final : public TextSolutionWriter {
 public:
  explicit KmlWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  void appendHeader(const SolutionMeta& meta, std::string& out) override;
  bool appendRecord(const PosRecord& r, std::string& out) override;
  void appendFooter(std::string& out) override;

 private:
  std::string track_;  ///< "lon,lat,h " of every epoch, for the closing LineString
  std::size_t trackPoints_ = 0;
};

}  // namespace gss::io
