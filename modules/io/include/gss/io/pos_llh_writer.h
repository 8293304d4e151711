#pragma once
/** @file pos_llh_writer.h
 *  RTKLIB .pos, latitude/longitude/height flavour (rnx2rtkp's default output):
 *    %  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio
 *    1316 518400.000   35.160872529  139.613836777    69.8714   1   7   0.0058   0.0044   0.0136   0.0022  -0.0047  -0.0055   0.00   24.9
 *  Widths as measured on an rnx2rtkp 2.4.3 output: week %4d, tow %10.3f, lat/lon %14.9f (degrees,
 *  WGS-84), ellipsoidal height %10.4f, Q and ns %3d, standard deviations and signed square roots
 *  of the covariances %8.4f in the local north/east/up frame at the solution, age %6.2f, ratio
 *  %6.1f. Read by pos2kml and rtkplot, and by gss::io::readPos. */
#include <string>

#include "gss/io/solution_writer.h"

namespace gss::io {

/** Formats one record line (no newline); false if a value is not finite. */
bool formatPosLlhRecord(const PosRecord& r, std::string& line);
std::string posLlhColumnCaption();

class PosLlhWriter final : public TextSolutionWriter {
 public:
  explicit PosLlhWriter(std::string path) : TextSolutionWriter(std::move(path)) {}

 protected:
  void appendHeader(const SolutionMeta& meta, std::string& out) override;
  bool appendRecord(const PosRecord& r, std::string& out) override;
};

}  // namespace gss::io
