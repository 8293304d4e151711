// Example for doc/rawlog.md: reading a gssrtk rawlog from one's own MRPT code, with nothing but
// MRPT's API and our class headers (link with libgss_obs.so). Compiled by test_doc_example.cpp.
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/serialization/CArchive.h>

#include <iostream>

#include "gss/obs/CObservationGnssNav.h"
#include "gss/obs/CObservationGnssRaw.h"

/** Prints one line per GNSS epoch; returns the number of epochs read. */
inline std::size_t printGnssEpochs(const std::string& path, std::ostream& out) {
  mrpt::io::CFileGZInputStream file(path);
  auto archive = mrpt::serialization::archiveFrom(file);
  std::size_t epochs = 0;
  for (;;) {
    mrpt::serialization::CSerializable::Ptr object;
    try {
      object = archive.ReadObject();
    } catch (const mrpt::serialization::CExceptionEOF&) {
      break;  // end of the rawlog
    }
    if (auto raw = std::dynamic_pointer_cast<gss::obs::CObservationGnssRaw>(object)) {
      const auto& e = raw->epoch;  // gss::gnss::ObservationEpoch: exact GPST time, satellites, signals
      out << raw->sensorLabel << " " << e.time.toString(1) << " " << e.satellites.size() << " sats";
      if (!e.satellites.empty() && e.satellites[0].numSignals > 0)
        out << ", " << e.satellites[0].sat.toString() << " C" << e.signals[0].code.toString() << " = "
            << e.signals[0].pseudorange_m << " m";
      out << "\n";
      ++epochs;
    } else if (auto nav = std::dynamic_pointer_cast<gss::obs::CObservationGnssNav>(object)) {
      out << "navigation: " << nav->nav.kepler.size() << " + " << nav->nav.glonass.size() << " ephemerides\n";
    }
  }
  return epochs;
}
