#pragma once
/** @file plot_figures.h
 *  The four figures of `gssrtk plot`, built as plot::Figure data from solutions (no drawing here,
 *  no MRPT): ENU errors against time for several solutions, the horizontal track coloured by Q,
 *  satellites / ratio / Q against time, and the rover's sky plot. Time axes show GPST time of day;
 *  a step longer than 1.5 x the median epoch step breaks a line (no line across an outage). */
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/epoch_source.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/satellite.h"
#include "gss/io/plot_figure.h"
#include "gss/io/solution_eval.h"

namespace gss::io::plot {

/** Colour and legend text of an RTKLIB quality flag Q (1 Fix green, 2 Float orange, 4 DGPS blue,
 *  5 Single red, ...). */
Colour qualityColour(int q);
const char* qualityName(int q);

/** Per-epoch errors of one solution against truth (SolutionEvaluator::evaluate). */
struct LabelledErrors {
  std::string label;
  std::vector<EpochError> errors;  ///< time order
};

/** East, north and up error [m] against time, one panel each, the solutions overlaid in the
 *  palette's colours. `limit_m` fixes every y range to +-limit_m (points beyond are clipped). */
Figure errorsFigure(const std::vector<LabelledErrors>& solutions, const std::string& subtitle,
                    std::optional<double> limit_m = std::nullopt);

/** Horizontal track in the ENU frame at `originEcef_m` [m], drawn to scale, dots coloured by Q
 *  over a thin grey line in time order. */
Figure trackFigure(const std::vector<SolutionEpoch>& solution, const Eigen::Vector3d& originEcef_m,
                   const std::string& subtitle);

/** Number of satellites and ratio against time, and a band of Q colours. */
Figure timelineFigure(const std::vector<SolutionEpoch>& solution, const std::string& subtitle);

/** A satellite's direction at one instant. */
struct SkyPoint {
  gnss::GpsTime time;
  double az_deg = 0, el_deg = 0;
};
struct SkyTrack {
  gnss::SatId sat;
  std::vector<SkyPoint> points;  ///< time order
};

/** Directions of the satellites the rover observes, every `interval_s` (the first epoch, then the
 *  first epoch at least interval_s later, ...): SPP position of the epoch, then the azimuth and
 *  elevation the solver computed for each satellite with an ephemeris (above the horizon).
 *  Epochs without an SPP solution are skipped. Throws gnss::InputError from the reader. */
std::vector<SkyTrack> skyTracks(gnss::EpochSource& rover, const gnss::EphemerisStore& ephemerides, double interval_s);

/** Polar sky plot of `tracks`, coloured by system, a PRN label at the end of each track. */
Figure skyFigure(const std::vector<SkyTrack>& tracks, const std::string& subtitle);

}  // namespace gss::io::plot
