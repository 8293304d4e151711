#include "gss/obs/solution_mrpt_writers.h"

#include <mrpt/core/Clock.h>
#include <mrpt/math/CMatrixFixed.h>
#include <mrpt/obs/CObservationComment.h>
#include <mrpt/obs/CObservationGPS.h>
#include <mrpt/obs/gnss_messages_ascii_nmea.h>
#include <mrpt/obs/gnss_messages_topcon.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/io/csv_solution_writer.h"
#include "gss/io/local_frame.h"
#include "gss/io/nmea.h"
#include "gss/obs/rawlog_io.h"

namespace gss::obs {

namespace {

/** Detects CObservationGPS::covariance_enu (newer MRPT releases). */
template <typename T, typename = void>
struct HasCovarianceEnu : std::false_type {};
template <typename T>
struct HasCovarianceEnu<T, std::void_t<decltype(std::declval<T&>().covariance_enu)>> : std::true_type {};

template <typename Obs>
void setCovarianceEnu(Obs& o, const Eigen::Matrix3d& C) {
  if constexpr (HasCovarianceEnu<Obs>::value) {
    mrpt::math::CMatrixDouble33 m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = C(i, j);
    o.covariance_enu = m;
  } else {
    (void)o;
    (void)C;
  }
}

class GpsSolutionRawlogWriter final : public io::SolutionWriter {
 public:
  explicit GpsSolutionRawlogWriter(std::string path) : path_(std::move(path)), stagedPath_(path_ + ".tmp~") {
    try {
      rawlog_.emplace(stagedPath_);
    } catch (const std::exception& e) {
      throw gnss::InputError(path_, 0, std::string("cannot create output file: ") + e.what());
    }
  }
  ~GpsSolutionRawlogWriter() override {
    rawlog_.reset();  // removes its own temporary file when not closed
    std::error_code ec;
    if (!published_) std::filesystem::remove(stagedPath_, ec);
  }

  /** The run description goes into a CObservationComment written just before the first epoch,
   *  with that epoch's timestamp (MRPT would stamp it with the wall clock). */
  void writeHeader(const io::SolutionMeta& meta) override {
    comment_ = meta.program + " solution, mode " + meta.mode + "\n";
    for (const std::string& f : meta.inputFiles) comment_ += "input: " + f + "\n";
    if (meta.origin_ecef_m)
      comment_ += io::originComment(io::LocalFrame(*meta.origin_ecef_m), meta.originSource).substr(2) + "\n";
    comment_ += "per epoch: CObservationGPS 'GNSS_SOLUTION' with NMEA_GGA (altitude = ellipsoidal height) and "
                "TOPCON_PZS (ECEF position and covariance, m^2)\n";
  }

  bool write(const io::PosRecord& r) override {
    if (!rawlog_ || !io::isWritableRecord(r) || io::nmea::ggaQuality(r.quality) == 0) {
      ++rejected_;
      return false;
    }
    const gnss::Geodetic g = gnss::ecefToGeodetic(r.position_m);
    const gnss::CalendarTime utc = io::utcCalendar(r.time, 3);
    const Eigen::Matrix3d C = io::enuCovarianceAt(r.position_m, r.covariance_m2);

    mrpt::obs::CObservationGPS obs;
    obs.sensorLabel = "GNSS_SOLUTION";
    obs.timestamp = mrpt::Clock::fromDouble(io::unixTimeUtc_s(r.time));
    obs.originalReceivedTimestamp = obs.timestamp;
    obs.has_satellite_timestamp = true;

    mrpt::obs::gnss::Message_NMEA_GGA gga;
    gga.fields.UTCTime.hour = uint8_t(utc.hour);
    gga.fields.UTCTime.minute = uint8_t(utc.minute);
    gga.fields.UTCTime.sec = utc.second;
    gga.fields.latitude_degrees = g.lat_rad * gnss::kRadToDeg;
    gga.fields.longitude_degrees = g.lon_rad * gnss::kRadToDeg;
    gga.fields.fix_quality = uint8_t(io::nmea::ggaQuality(r.quality));
    gga.fields.altitude_meters = g.height_m;
    gga.fields.geoidal_distance = 0.0;
    gga.fields.orthometric_altitude = g.height_m;
    gga.fields.corrected_orthometric_altitude = g.height_m;
    gga.fields.satellitesUsed = uint32_t(r.numSatellites);
    gga.fields.thereis_HDOP = false;
    obs.setMsg(gga);

    // Topcon PZS carries the ECEF position and its covariance (GRIL "SP": x, y, z, clock; metres
    // squared): the only message of MRPT 2.5 that stores a full position covariance and deserializes.
    mrpt::obs::gnss::Message_TOPCON_PZS pzs;
    pzs.latitude_degrees = gga.fields.latitude_degrees;
    pzs.longitude_degrees = gga.fields.longitude_degrees;
    pzs.height_meters = pzs.RTK_height_meters = g.height_m;
    pzs.Fix = 1;
    pzs.hasCartesianPosVel = true;
    pzs.cartesian_x = r.position_m.x();
    pzs.cartesian_y = r.position_m.y();
    pzs.cartesian_z = r.position_m.z();
    pzs.hasPosCov = true;
    pzs.pos_covariance.setZero();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pzs.pos_covariance(i, j) = float(r.covariance_m2(i, j));
    obs.setMsg(pzs);
    setCovarianceEnu(obs, C);

    if (!comment_.empty()) {
      mrpt::obs::CObservationComment comment;
      comment.sensorLabel = "GNSS_SOLUTION_INFO";
      comment.timestamp = obs.timestamp;
      comment.text = std::move(comment_);
      comment_.clear();
      rawlog_->write(comment);
    }
    rawlog_->write(obs);
    ++records_;
    return true;
  }

  void finish() override {
    if (finished_) return;
    if (!rawlog_) throw gnss::InputError(path_, 0, "output already closed");
    try {
      rawlog_->close();  // renames its .tmp to stagedPath_
    } catch (const std::exception& e) {
      rawlog_.reset();
      throw gnss::InputError(path_, 0, std::string("write error: ") + e.what());
    }
    rawlog_.reset();
    finished_ = true;
  }

  void publish() override {
    if (!finished_) throw gnss::InputError(path_, 0, "output not finished before publishing");
    std::error_code ec;
    std::filesystem::rename(stagedPath_, path_, ec);
    if (ec) throw gnss::InputError(path_, 0, "cannot rename temporary output: " + ec.message());
    published_ = true;
  }

  const std::string& path() const override { return path_; }
  std::size_t recordsWritten() const override { return records_; }
  std::size_t recordsRejected() const override { return rejected_; }

 private:
  std::string path_, stagedPath_;
  std::optional<RawlogWriter> rawlog_;
  std::string comment_;
  std::size_t records_ = 0, rejected_ = 0;
  bool finished_ = false, published_ = false;
};

class Pose3dTextSolutionWriter final : public io::TextSolutionWriter {
 public:
  explicit Pose3dTextSolutionWriter(std::string path) : io::TextSolutionWriter(std::move(path)) {}

 protected:
  void appendHeader(const io::SolutionMeta& meta, std::string& out) override {
    if (!meta.origin_ecef_m) throw std::invalid_argument("pose3d output " + path() + " needs an origin");
    frame_.emplace(*meta.origin_ecef_m);
    out += "# " + meta.program + " solution, mode " + meta.mode + ": mrpt::poses::CPose3DInterpolator text\n";
    out += io::originComment(*frame_, meta.originSource) + "\n";
    out += "# t x y z yaw pitch roll: t UNIX time UTC [s], x y z east north up [m] at the origin, angles [rad]\n";
  }
  bool appendRecord(const io::PosRecord& r, std::string& out) override {
    if (!frame_) return false;
    const Eigen::Vector3d enu = frame_->toEnu(r.position_m);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.6f %.4f %.4f %.4f 0 0 0\n", io::unixTimeUtc_s(r.time),
                  io::printable(enu.x(), 4), io::printable(enu.y(), 4), io::printable(enu.z(), 4));
    out += buf;
    return true;
  }

 private:
  std::optional<io::LocalFrame> frame_;
};

}  // namespace

std::unique_ptr<io::SolutionWriter> openMrptSolutionWriter(const std::string& kind, const std::string& path) {
  if (kind == "rawlog") return std::make_unique<GpsSolutionRawlogWriter>(path);
  if (kind == "pose3d") return std::make_unique<Pose3dTextSolutionWriter>(path);
  throw std::invalid_argument("no MRPT solution writer for format '" + kind + "'");
}

}  // namespace gss::obs
