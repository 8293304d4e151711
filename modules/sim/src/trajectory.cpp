#include "gss/sim/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/line_reader.h"
#include "gss/sim/random.h"

namespace gss::sim {

namespace {
constexpr double kPi = gnss::kPi;
Eigen::Vector2d dir(double heading_rad) { return {std::sin(heading_rad), std::cos(heading_rad)}; }
}  // namespace

LocalTrajectory::LocalTrajectory(const Eigen::Vector3d& originEcef_m, const gnss::GpsTime& start)
    : origin_m_(originEcef_m), start_(start) {
  enuToEcef_ = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(originEcef_m)).transpose();
}

TrajectoryState LocalTrajectory::at(const gnss::GpsTime& t) const {
  const Local l = local(t - start_);
  TrajectoryState s;
  s.pos_m = origin_m_ + enuToEcef_ * l.enu_m;
  s.vel_mps = enuToEcef_ * l.vel_mps;
  s.heading_rad = l.heading_rad;
  s.speed_mps = l.vel_mps.norm();
  return s;
}

// ---- straight road, back and forth ----------------------------------------------------------

StraightTrajectory::StraightTrajectory(const Eigen::Vector3d& startEcef_m, const gnss::GpsTime& start,
                                       double heading_rad, double length_m, double speed_mps, double accel_mps2,
                                       double stop_s)
    : LocalTrajectory(startEcef_m, start),
      heading_rad_(heading_rad),
      length_m_(length_m),
      speed_mps_(std::min(speed_mps, std::sqrt(accel_mps2 * length_m))),  // v^2/a <= L: reach the cruise speed
      accel_mps2_(accel_mps2),
      stop_s_(stop_s) {
  const double ta = speed_mps_ / accel_mps2_;
  legDuration_s_ = 2 * ta + (length_m_ - speed_mps_ * ta) / speed_mps_ + stop_s_;
}

std::string StraightTrajectory::describe() const {
  char b[160];
  std::snprintf(b, sizeof b, "straight road %.0f m at %.1f m/s, heading %.1f deg, stops %.0f s at the ends", length_m_,
                speed_mps_, heading_rad_ * gnss::kRadToDeg, stop_s_);
  return b;
}

LocalTrajectory::Local StraightTrajectory::local(double t_s) const {
  const double tt = std::max(0.0, t_s);
  const auto leg = int64_t(std::floor(tt / legDuration_s_));
  const double tau = tt - double(leg) * legDuration_s_;
  const double v = speed_mps_, a = accel_mps2_, ta = v / a;
  const double tc = (length_m_ - v * ta) / v;
  double s = 0, speed = 0;
  if (tau < ta) s = 0.5 * a * tau * tau, speed = a * tau;
  else if (tau < ta + tc) s = 0.5 * v * ta + v * (tau - ta), speed = v;
  else if (tau < 2 * ta + tc) {
    const double tb = tau - ta - tc;
    s = 0.5 * v * ta + v * tc + v * tb - 0.5 * a * tb * tb, speed = v - a * tb;
  } else s = length_m_, speed = 0;
  const bool back = (leg % 2) != 0;
  const double h = back ? heading_rad_ + kPi : heading_rad_;
  const Eigen::Vector2d p = back ? dir(heading_rad_) * (length_m_ - s) : dir(heading_rad_) * s;
  Local l;
  l.enu_m << p.x(), p.y(), 0.0;
  const Eigen::Vector2d vel = dir(h) * speed;
  l.vel_mps << vel.x(), vel.y(), 0.0;
  l.heading_rad = h;
  return l;
}

// ---- loop -------------------------------------------------------------------------------------

LoopTrajectory::LoopTrajectory(const Eigen::Vector3d& startEcef_m, const gnss::GpsTime& start, double radius_m,
                               double speed_mps)
    : LocalTrajectory(startEcef_m, start), radius_m_(radius_m), speed_mps_(speed_mps) {}

std::string LoopTrajectory::describe() const {
  char b[96];
  std::snprintf(b, sizeof b, "loop of radius %.0f m at %.1f m/s (clockwise)", radius_m_, speed_mps_);
  return b;
}

LocalTrajectory::Local LoopTrajectory::local(double t_s) const {
  // Azimuth phi of the antenna seen from the centre (radius_m east of the start), growing clockwise.
  const double phi = 1.5 * kPi + speed_mps_ * t_s / radius_m_;
  Local l;
  l.enu_m << radius_m_ + radius_m_ * std::sin(phi), radius_m_ * std::cos(phi), 0.0;
  l.vel_mps << speed_mps_ * std::cos(phi), -speed_mps_ * std::sin(phi), 0.0;
  l.heading_rad = std::atan2(std::cos(phi), -std::sin(phi));
  return l;
}

// ---- city grid --------------------------------------------------------------------------------

void CityGridTrajectory::addStraight(double& t, Eigen::Vector2d& p, double heading, double length, double v0,
                                     double v1) {
  const double a = s_.accel_mps2;
  double vp = s_.speed_mps;
  // Peak speed reachable on this length: (vp^2 - v0^2)/2a + (vp^2 - v1^2)/2a <= length.
  const double vpMax = std::sqrt(std::max(0.0, (2 * a * length + v0 * v0 + v1 * v1) / 2));
  vp = std::max({std::min(vp, vpMax), v0, v1, 0.1});
  const double d1 = std::max(0.0, (vp * vp - v0 * v0) / (2 * a)), d3 = std::max(0.0, (vp * vp - v1 * v1) / (2 * a));
  const double d2 = std::max(0.0, length - d1 - d3);
  auto push = [&](double dist, double va, double vb) {
    if (dist <= 1e-9) return;
    const double dur = 2 * dist / (va + vb);
    plan_.push_back({t, dur, p, heading, va, (vb - va) / dur, 0.0, 0.0});
    t += dur;
    p += dir(heading) * dist;
  };
  push(d1, v0, vp);
  push(d2, vp, vp);
  push(d3, vp, v1);
}

CityGridTrajectory::CityGridTrajectory(const Eigen::Vector3d& startEcef_m, const gnss::GpsTime& start,
                                       double duration_s, const CityGridSettings& s)
    : LocalTrajectory(startEcef_m, start), s_(s) {
  RandomStream rng(s.seed, 0x617269);
  double t = 0, v = 0, h = s.startHeading_rad, toNext = s.blockLength_m / 2;
  Eigen::Vector2d p(0, 0);
  const double r = s.turnRadius_m;
  while (t <= duration_s + 1) {
    const bool turn = rng.chance(s.turnProbability);
    const double side = rng.chance(0.5) ? 1.0 : -1.0;
    const bool stop = rng.chance(s.stopProbability);
    const double vEnd = stop ? 0.0 : (turn ? s.turnSpeed_mps : s.speed_mps);
    addStraight(t, p, h, turn ? toNext - r : toNext, v, vEnd);
    v = vEnd;
    if (stop) {
      const double wait = std::max(1.0, rng.exponential(s.stopMean_s));
      plan_.push_back({t, wait, p, h, 0.0, 0.0, 0.0, 0.0});
      t += wait;
    }
    if (turn) {
      const double len = 0.5 * kPi * r, v1 = s.turnSpeed_mps;
      const double dur = 2 * len / (v + v1);
      plan_.push_back({t, dur, p, h, v, (v1 - v) / dur, side, r});
      const Eigen::Vector2d n0 = side * Eigen::Vector2d(std::cos(h), -std::sin(h));  // towards the centre
      const double h1 = h + side * 0.5 * kPi;
      p = p + r * n0 - r * side * Eigen::Vector2d(std::cos(h1), -std::sin(h1));
      h = h1;
      v = v1;
      t += dur;
      toNext = s.blockLength_m - r;
    } else {
      toNext = s.blockLength_m;
    }
  }
}

std::string CityGridTrajectory::describe() const {
  char b[160];
  std::snprintf(b, sizeof b, "city grid: blocks %.0f m, %.1f m/s, turns %.0f%%, stops %.0f%% (mean %.0f s)",
                s_.blockLength_m, s_.speed_mps, 100 * s_.turnProbability, 100 * s_.stopProbability, s_.stopMean_s);
  return b;
}

LocalTrajectory::Local CityGridTrajectory::local(double t_s) const {
  auto it = std::upper_bound(plan_.begin(), plan_.end(), t_s, [](double t, const Segment& sg) { return t < sg.t0_s; });
  const Segment& sg = it == plan_.begin() ? plan_.front() : *(it - 1);
  const double tau = std::clamp(t_s - sg.t0_s, 0.0, sg.duration_s);
  const double dist = sg.v0 * tau + 0.5 * sg.a * tau * tau, speed = sg.v0 + sg.a * tau;
  Local l;
  Eigen::Vector2d p;
  double h = sg.heading0_rad;
  if (sg.turn == 0.0) {
    p = sg.p0 + dir(h) * dist;
  } else {
    const auto toCentre = [&](double hh) -> Eigen::Vector2d { return sg.turn * Eigen::Vector2d(std::cos(hh), -std::sin(hh)); };
    const Eigen::Vector2d c = sg.p0 + sg.radius_m * toCentre(sg.heading0_rad);
    h = sg.heading0_rad + sg.turn * dist / sg.radius_m;
    p = c - sg.radius_m * toCentre(h);
  }
  l.enu_m << p.x(), p.y(), 0.0;
  const Eigen::Vector2d vel = dir(h) * speed;
  l.vel_mps << vel.x(), vel.y(), 0.0;
  l.heading_rad = std::remainder(h, 2 * kPi);
  return l;
}

// ---- truth CSV --------------------------------------------------------------------------------

CsvTrajectory::CsvTrajectory(const std::string& path) : path_(path) {
  gnss::FileLineReader in(path);
  std::string line;
  while (in.getLine(line)) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    double v[5];
    const char* p = line.c_str();
    for (int i = 0; i < 5; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(p, &end);
      if (end == p || !std::isfinite(v[i]))
        throw gnss::InputError(path, in.lineNumber(), "expected gps_week,tow_s,x,y,z");
      p = end;
      while (*p == ' ' || *p == '\t') ++p;
      if (i < 4) {
        if (*p != ',') throw gnss::InputError(path, in.lineNumber(), "expected gps_week,tow_s,x,y,z");
        ++p;
      }
    }
    if (v[0] < 0 || v[0] > 9999 || v[1] < 0 || v[1] >= gnss::kSecondsPerWeek + 1)
      throw gnss::InputError(path, in.lineNumber(), "week or time of week out of range");
    const gnss::GpsTime t = gnss::GpsTime::fromWeekTow(int(v[0]), v[1]);
    if (!times_.empty() && !(t > times_.back()))
      throw gnss::InputError(path, in.lineNumber(), "time does not increase");
    times_.push_back(t);
    pos_.emplace_back(v[2], v[3], v[4]);
  }
  if (times_.size() < 2) throw gnss::InputError(path, in.lineNumber(), "fewer than two trajectory points");
  // Heading from the ENU direction of motion; kept through stops (speed < 0.3 m/s).
  const gnss::Geodetic g0 = gnss::ecefToGeodetic(pos_.front());
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(g0);
  double h = 0;
  heading_rad_.resize(times_.size());
  for (std::size_t i = 0; i < times_.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b2 = std::min(i + 1, times_.size() - 1);
    const Eigen::Vector3d v = R * (pos_[b2] - pos_[a]) / (times_[b2] - times_[a]);
    if (std::hypot(v.x(), v.y()) > 0.3) h = std::atan2(v.x(), v.y());
    heading_rad_[i] = h;
  }
  for (std::size_t i = 0; i < times_.size() && heading_rad_[i] == 0.0; ++i) heading_rad_[i] = h;
}

bool CsvTrajectory::covers(const gnss::GpsTime& t) const {
  return t >= times_.front() - 1e-6 && t <= times_.back() + 1e-6;
}

TrajectoryState CsvTrajectory::at(const gnss::GpsTime& t) const {
  const std::size_t n = times_.size();
  auto it = std::upper_bound(times_.begin(), times_.end(), t);
  std::size_t i1 = std::size_t(it - times_.begin());
  i1 = std::clamp<std::size_t>(i1, 1, n - 1);
  const std::size_t i0 = i1 - 1;
  const auto vel = [&](std::size_t i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, n - 1);
    return Eigen::Vector3d((pos_[b] - pos_[a]) / (times_[b] - times_[a]));
  };
  const double h = times_[i1] - times_[i0];
  const double s = std::clamp((t - times_[i0]) / h, 0.0, 1.0);
  const Eigen::Vector3d m0 = vel(i0) * h, m1 = vel(i1) * h;
  // Cubic Hermite basis.
  const double s2 = s * s, s3 = s2 * s;
  TrajectoryState st;
  st.pos_m = (2 * s3 - 3 * s2 + 1) * pos_[i0] + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * pos_[i1] + (s3 - s2) * m1;
  st.vel_mps = ((6 * s2 - 6 * s) * pos_[i0] + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * pos_[i1] +
                (3 * s2 - 2 * s) * m1) / h;
  st.speed_mps = st.vel_mps.norm();
  st.heading_rad = s < 0.5 ? heading_rad_[i0] : heading_rad_[i1];
  if (st.speed_mps > 0.3) {
    const Eigen::Vector3d venu = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(st.pos_m)) * st.vel_mps;
    st.heading_rad = std::atan2(venu.x(), venu.y());
  }
  return st;
}

TruthCsvWriter::TruthCsvWriter(const std::string& path, const std::vector<std::string>& comments) : path_(path) {
  f_ = std::fopen((path + ".tmp").c_str(), "w");
  if (!f_) throw std::runtime_error("cannot create " + path + ".tmp");
  std::fprintf(f_, "# gps_week,tow_s,x_ecef_m,y_ecef_m,z_ecef_m\n");
  for (const std::string& c : comments) std::fprintf(f_, "# %s\n", c.c_str());
}

TruthCsvWriter::~TruthCsvWriter() {
  if (f_) {
    std::fclose(f_);
    std::remove((path_ + ".tmp").c_str());
  }
}

void TruthCsvWriter::write(const gnss::GpsTime& t, const Eigen::Vector3d& p) {
  std::fprintf(f_, "%d,%.4f,%.4f,%.4f,%.4f\n", t.week(), t.tow_s(), p.x(), p.y(), p.z());
}

void TruthCsvWriter::close() {
  const bool ok = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || std::rename((path_ + ".tmp").c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot write " + path_);
}

}  // namespace gss::sim
