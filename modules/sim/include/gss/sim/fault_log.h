#pragma once
/** @file fault_log.h
 *  The list of injected faults and environment changes, one CSV line each:
 *  `gps_week,tow_s,receiver,sat,signal,kind,value,lli`. Kinds: slip (value = cycles), lock_loss
 *  (value = seconds without signal), outlier (value = metres added to the code), outage_start /
 *  outage_end, canyon_start / canyon_end, nlos_start (value = excess path m; the arc restarts) / nlos_end. For
 *  evaluation only: solvers must never read it. */
#include <cstdio>
#include <string>

#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"

namespace gss::sim {

class FaultLog {
 public:
  FaultLog() = default;  ///< discards everything (counts only)
  explicit FaultLog(const std::string& path);
  ~FaultLog();
  FaultLog(const FaultLog&) = delete;
  FaultLog& operator=(const FaultLog&) = delete;

  void add(const gnss::GpsTime& t, const char* receiver, const std::string& sat, const std::string& signal,
           const char* kind, double value, bool lli);
  void close();
  std::size_t count(const std::string& kind) const;

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::size_t slips_ = 0, lockLosses_ = 0, outliers_ = 0, outages_ = 0, canyons_ = 0;
};

}  // namespace gss::sim
