#include "gss/io/pos_writer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "gss/gnss/error.h"

namespace gss::io {

namespace {
/** sign(c) sqrt(|c|): RTKLIB's way of printing a covariance in metres. */
double signedSqrt(double c) { return c < 0.0 ? -std::sqrt(-c) : std::sqrt(c); }

void appendf(std::string& out, const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  out += buf;
}
}  // namespace

std::string posColumnCaption() {
  // The time caption is as wide as the "wwww ssssss.sss" field; numbers are right-aligned below.
  return "%  GPST         "
         "     x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)"
         "  sdzx(m) age(s)  ratio";
}

bool formatPosRecord(const PosRecord& r, std::string& line) {
  const Eigen::Matrix3d& C = r.covariance_m2;
  if (!r.position_m.allFinite() || !C.allFinite() || !std::isfinite(r.age_s) || !std::isfinite(r.ratio)) return false;
  // Round the time of week to the printed millisecond first, so that 604799.9996 reads as the next week.
  int week = r.time.week();
  double tow = std::round(r.time.tow_s() * 1e3) / 1e3;
  if (tow >= 604800.0) {
    tow -= 604800.0;
    ++week;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%4d %10.3f", week, tow);
  line.assign(buf);
  for (int i = 0; i < 3; ++i) appendf(line, " %14.4f", r.position_m[i]);
  std::snprintf(buf, sizeof buf, " %3d %3d", int(r.quality), r.numSatellites);
  line += buf;
  for (int i = 0; i < 3; ++i) appendf(line, " %8.4f", std::sqrt(std::max(C(i, i), 0.0)));
  appendf(line, " %8.4f", signedSqrt(C(0, 1)));
  appendf(line, " %8.4f", signedSqrt(C(1, 2)));
  appendf(line, " %8.4f", signedSqrt(C(2, 0)));
  appendf(line, " %6.2f", r.age_s);
  appendf(line, " %6.1f", r.ratio);
  return true;
}

PosWriter::PosWriter(std::string path) : path_(std::move(path)), tempPath_(path_ + ".tmp~") {
  file_ = std::fopen(tempPath_.c_str(), "w");
  if (!file_) throw gnss::InputError(path_, 0, std::string("cannot create output file: ") + std::strerror(errno));
}

PosWriter::~PosWriter() { discard(); }

void PosWriter::writeHeader(const PosHeader& h) {
  if (!file_) return;
  std::fprintf(file_, "%% program   : %s\n", h.program.c_str());
  for (const std::string& f : h.inputFiles) std::fprintf(file_, "%% inp file  : %s\n", f.c_str());
  std::fprintf(file_, "%% pos mode  : %s\n", h.mode.c_str());
  for (const std::string& o : h.options) std::fprintf(file_, "%% %s\n", o.c_str());
  std::fprintf(file_, "%%\n");
  std::fprintf(file_, "%% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n");
  std::fprintf(file_, "%s\n", posColumnCaption().c_str());
}

bool PosWriter::write(const PosRecord& r) {
  if (!file_) return false;
  if (!formatPosRecord(r, line_)) {
    ++rejected_;
    return false;
  }
  line_ += '\n';
  std::fwrite(line_.data(), 1, line_.size(), file_);
  ++records_;
  return true;
}

void PosWriter::commit() {
  if (!file_) throw gnss::InputError(path_, 0, "output already closed");
  const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  std::error_code ec;
  if (!ok || !closed) {
    std::filesystem::remove(tempPath_, ec);
    throw gnss::InputError(path_, 0, "write error (disk full?)");
  }
  std::filesystem::rename(tempPath_, path_, ec);
  if (ec) {
    std::filesystem::remove(tempPath_, ec);
    throw gnss::InputError(path_, 0, "cannot rename temporary output: " + ec.message());
  }
}

void PosWriter::discard() {
  if (!file_) return;
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(tempPath_, ec);
}

}  // namespace gss::io
