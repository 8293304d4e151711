#pragma once
/** @file geojson_writer.h
 *  GeoJSON (RFC 7946) FeatureCollection: one Point Feature per epoch, then one LineString Feature
 *  of the whole track (from two epochs on: a LineString needs two positions). Positions are
 *  [longitude, latitude, height] (RFC 7946 order; degrees WGS-84, height above the ellipsoid,
 *  which is what RFC 7946 section 4 defines). Point properties:
 *    time (UTC ISO 8601), gps_week, tow_s, q (RTKLIB quality), quality ("fix", "float", ...),
 *    ns, sde_m, sdn_m, sdu_m (local frame at the point), ratio.
 *  The LineString's properties: name "track", epochs. */
#include <string>

#include "gss/io/solution_writer.h"

namespace gss::io {

class GeoJsonWriter final : public TextSolutionWriter {
 public:
  explicit GeoJsonWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  void appendHeader(const SolutionMeta& meta, std::string& out) override;
  bool appendRecord(const PosRecord& r, std::string& out) override;
  void appendFooter(std::string& out) override;

 private:
  std::string track_;  ///< "[lon,lat,h]" of every epoch, comma separated
  std::size_t points_ = 0;
};

}  // namespace gss::io
