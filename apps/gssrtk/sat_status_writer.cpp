#include "sat_status_writer.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"

namespace gss::app {

SatStatusWriter::SatStatusWriter(std::string path) : path_(std::move(path)), tempPath_(path_ + ".tmp~") {
  file_ = std::fopen(tempPath_.c_str(), "w");
  if (!file_) throw gnss::InputError(path_, 0, std::string("cannot create output file: ") + std::strerror(errno));
  std::fprintf(file_, "# week,tow_s,sat,used,az_deg,el_deg,residual_m,sigma_m\n");
}

SatStatusWriter::~SatStatusWriter() {
  if (!file_) return;
  std::fclose(file_);
  std::error_code ec;
  std::filesystem::remove(tempPath_, ec);
}

void SatStatusWriter::write(const gnss::SppSolution& sol) {
  const int week = sol.time.week();
  const double tow = sol.time.tow_s();
  for (const gnss::SppSatelliteResult& s : sol.satellites) {
    if (!std::isfinite(s.az_rad) || !std::isfinite(s.el_rad)) continue;
    const int used = s.excluded ? -1 : (s.used ? 1 : 0);
    const double res = std::isfinite(s.residual_m) && s.used ? s.residual_m : 0.0;
    std::fprintf(file_, "%d,%.3f,%s,%d,%.4f,%.4f,%.4f,%.4f\n", week, tow, s.sat.toString().c_str(), used,
                 s.az_rad * gnss::kRadToDeg, s.el_rad * gnss::kRadToDeg, res, s.used ? s.sigma_m : 0.0);
  }
}

void SatStatusWriter::commit() {
  const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  if (ok) std::filesystem::rename(tempPath_, path_, ec);
  if (!ok || ec) {
    std::filesystem::remove(tempPath_, ec);
    throw gnss::InputError(path_, 0, "cannot write output file");
  }
}

}  // namespace gss::app
