#pragma once
/** @file trajectory.h
 *  Rover trajectories: antenna position and velocity (ECEF) and heading at any GPST instant.
 *  Generated ones are laid out in the local ENU frame of a start point and need O(1) memory
 *  (the city grid keeps its plan of segments: a few per 100 m of road). A truth CSV
 *  (`gps_week,tow_s,x,y,z`) is read whole and interpolated (cubic Hermite with finite-difference
 *  velocities), which is what the Spirent 10 Hz truth needs. */
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/geodesy.h"
#include "gss/gnss/time.h"

namespace gss::sim {

struct TrajectoryState {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();  ///< ECEF
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();
  double heading_rad = 0;  ///< direction of travel from north, clockwise (kept while stopped)
  double speed_mps = 0;
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  virtual TrajectoryState at(const gnss::GpsTime& t) const = 0;
  /** Time span over which at() is meaningful (generated: unbounded). */
  virtual bool covers(const gnss::GpsTime& t) const { (void)t; return true; }
  virtual std::string describe() const = 0;
};

/** A path in a local ENU plane: position, velocity and heading as functions of time since start. */
class LocalTrajectory : public Trajectory {
 public:
  LocalTrajectory(const Eigen::Vector3d& originEcef_m, const gnss::GpsTime& start);
  TrajectoryState at(const gnss::GpsTime& t) const final;

 protected:
  struct Local {
    Eigen::Vector3d enu_m = Eigen::Vector3d::Zero(), vel_mps = Eigen::Vector3d::Zero();
    double heading_rad = 0;
  };
  virtual Local local(double t_s) const = 0;

 private:
  Eigen::Vector3d origin_m_;
  Eigen::Matrix3d enuToEcef_;
  gnss::GpsTime start_;
};

class StaticTrajectory final : public LocalTrajectory {
 public:
  StaticTrajectory(const Eigen::Vector3d& posEcef_m, double heading_rad)
      : LocalTrajectory(posEcef_m, gnss::GpsTime()), heading_rad_(heading_rad) {}
  std::string describe() const override { return "static"; }

 private:
  Local local(double) const override { Local l; l.heading_rad = heading_rad_; return l; }
  double heading_rad_;
};

/** Back and forth along a straight road of `length_m`: accelerate at `accel_mps2` to `speed_mps`,
 *  cruise, brake to a stop, wait `stop_s`, turn round (heading += 180 deg) and drive back. */
class StraightTrajectory final : public LocalTrajectory {
 public:
  StraightTrajectory(const Eigen::Vector3d& startEcef_m, const gnss::GpsTime& start, double heading_rad, double length_m,
                     double speed_mps, double accel_mps2, double stop_s);
  std::string describe() const override;

 private:
  Local local(double t_s) const override;
  double heading_rad_, length_m_, speed_mps_, accel_mps2_, stop_s_;
  double legDuration_s_;
};

/** A circle of `radius_m` at constant `speed_mps`, centre `radius_m` east of the start point. */
class LoopTrajectory final : public LocalTrajectory {
 public:
  LoopTrajectory(const Eigen::Vector3d& startEcef_m, const gnss::GpsTime& start, double radius_m, double speed_mps);
  std::string describe() const override;

 private:
  Local local(double t_s) const override;
  double radius_m_, speed_mps_;
};

struct CityGridSettings {
  double blockLength_m = 120;    ///< distance between intersections
  double speed_mps = 10;         ///< cruise speed
  double accel_mps2 = 1.5;       ///< acceleration and braking
  double turnRadius_m = 8;       ///< radius of the quarter circle at a turn
  double turnSpeed_mps = 4;      ///< speed through a turn
  double turnProbability = 0.4;  ///< at each intersection: turn left or right (half each)
  double stopProbability = 0.3;  ///< at each intersection: stop (traffic light) before going on
  double stopMean_s = 20;        ///< mean stop duration (exponential)
  double startHeading_rad = 0;
  uint64_t seed = 1;
};

/** Manhattan-grid drive: straight blocks, stops and 90-degree turns at intersections, random
 *  choices from the seed. The plan of segments is built once for [0, duration_s]. */
class CityGridTrajectory final : public LocalTrajectory {
 public:
  CityGridTrajectory(const Eigen::Vector3d& startEcef_m, const gnss::GpsTime& start, double duration_s,
                     const CityGridSettings& s);
  std::string describe() const override;

 private:
  struct Segment {
    double t0_s, duration_s;
    Eigen::Vector2d p0;  ///< east, north at the start
    double heading0_rad;
    double v0, a;        ///< speed at start, constant acceleration along the path
    double turn;         ///< +1 right, -1 left, 0 straight (curvature sign for an arc)
    double radius_m;
  };
  Local local(double t_s) const override;
  void addStraight(double& t, Eigen::Vector2d& p, double heading, double length, double v0, double v1);
  CityGridSettings s_;
  std::vector<Segment> plan_;
};

/** Truth CSV `gps_week,tow_s,x,y,z` (lines starting with '#' and blank lines skipped). */
class CsvTrajectory final : public Trajectory {
 public:
  /** Throws gnss::InputError (file, line, problem) on a malformed line or time going backwards. */
  explicit CsvTrajectory(const std::string& path);
  TrajectoryState at(const gnss::GpsTime& t) const override;
  bool covers(const gnss::GpsTime& t) const override;
  std::string describe() const override { return "truth CSV " + path_; }
  gnss::GpsTime first() const { return times_.front(); }
  gnss::GpsTime last() const { return times_.back(); }

 private:
  std::string path_;
  std::vector<gnss::GpsTime> times_;
  std::vector<Eigen::Vector3d> pos_;
  std::vector<double> heading_rad_;
};

/** Appends truth lines `gps_week,tow_s,x,y,z` after a `#` comment header. */
class TruthCsvWriter {
 public:
  TruthCsvWriter(const std::string& path, const std::vector<std::string>& comments);
  ~TruthCsvWriter();
  TruthCsvWriter(const TruthCsvWriter&) = delete;
  TruthCsvWriter& operator=(const TruthCsvWriter&) = delete;
  void write(const gnss::GpsTime& t, const Eigen::Vector3d& pos_m);
  void close();

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
};

}  // namespace gss::sim
