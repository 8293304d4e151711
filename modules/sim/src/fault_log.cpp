#include "gss/sim/fault_log.h"

#include <cstring>
#include <stdexcept>

namespace gss::sim {

FaultLog::FaultLog(const std::string& path) : path_(path) {
  f_ = std::fopen((path + ".tmp").c_str(), "w");
  if (!f_) throw std::runtime_error("cannot create " + path + ".tmp");
  std::fprintf(f_, "# injected faults (evaluation only; solvers must not read this file)\n");
  std::fprintf(f_, "gps_week,tow_s,receiver,sat,signal,kind,value,lli\n");
}

FaultLog::~FaultLog() {
  if (f_) {
    std::fclose(f_);
    std::remove((path_ + ".tmp").c_str());
  }
}

void FaultLog::add(const gnss::GpsTime& t, const char* receiver, const std::string& sat, const std::string& signal,
                   const char* kind, double value, bool lli) {
  if (!std::strcmp(kind, "slip")) ++slips_;
  else if (!std::strcmp(kind, "lock_loss")) ++lockLosses_;
  else if (!std::strcmp(kind, "outlier")) ++outliers_;
  else if (!std::strcmp(kind, "outage_start")) ++outages_;
  else if (!std::strcmp(kind, "canyon_start")) ++canyons_;
  if (f_)
    std::fprintf(f_, "%d,%.3f,%s,%s,%s,%s,%.3f,%d\n", t.week(), t.tow_s(), receiver, sat.c_str(), signal.c_str(), kind,
                 value, lli ? 1 : 0);
}

void FaultLog::close() {
  if (!f_) return;
  const bool ok = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || std::rename((path_ + ".tmp").c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot write " + path_);
}

std::size_t FaultLog::count(const std::string& kind) const {
  if (kind == "slip") return slips_;
  if (kind == "lock_loss") return lockLosses_;
  if (kind == "outlier") return outliers_;
  if (kind == "outage_start") return outages_;
  if (kind == "canyon_start") return canyons_;
  return 0;
}

}  // namespace gss::sim
