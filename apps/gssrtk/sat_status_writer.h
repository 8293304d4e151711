#pragma once
/** @file sat_status_writer.h
 *  Per-epoch, per-satellite status of a solution (`--sat-status FILE`), one CSV line per satellite
 *  the estimator was offered:
 *    week,tow_s,sat,used,az_deg,el_deg,residual_m,sigma_m
 *  (week/tow of the receiver time tag; residual = measured - modelled code at the solution)
 *  with `used` 1 (in the solution), 0 (masked/unusable) or -1 (excluded by RAIM). Like the .pos
 *  file it is written under a temporary name and renamed on commit(). */
#include <cstdio>
#include <string>

#include "gss/gnss/spp.h"

namespace gss::app {

class SatStatusWriter {
 public:
  explicit SatStatusWriter(std::string path);  ///< throws gnss::InputError
  ~SatStatusWriter();
  SatStatusWriter(const SatStatusWriter&) = delete;
  SatStatusWriter& operator=(const SatStatusWriter&) = delete;

  void write(const gnss::SppSolution& sol);
  void commit();

 private:
  std::string path_, tempPath_;
  std::FILE* file_ = nullptr;
};

}  // namespace gss::app
