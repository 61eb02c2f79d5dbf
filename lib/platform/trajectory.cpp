#include "platform/trajectory.hpp"

#include <GeographicLib/Constants.hpp>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "geo/frame.hpp"
#include "sun/sun.hpp"

namespace umbra::platform {

namespace {

constexpr double kDeg = M_PI / 180;

// The rotation whose columns are the track frame's axes (x forward, y right, z down) in world coordinates.
Eigen::Quaterniond world_from_track(const Eigen::Vector3d& forward, const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = down.normalized();
  const Eigen::Vector3d x = (forward - forward.dot(z) * z).normalized();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Eigen::Quaterniond(r).normalized();
}

}  // namespace

Eigen::Quaterniond Pointing::track_from_body(double t) const {
  return (Eigen::AngleAxisd((yaw_deg + yaw_rate_deg_s * t) * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd((pitch_deg + pitch_rate_deg_s * t) * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd((roll_deg + roll_rate_deg_s * t) * kDeg, Eigen::Vector3d::UnitX()))
      .normalized();
}

FlightLine::FlightLine(const Eigen::Vector3d& start, const Eigen::Vector3d& velocity, const Eigen::Vector3d& up,
                       const Pointing& pointing)
    : start_(start), velocity_(velocity), pointing_(pointing) {
  if (!start.allFinite() || !velocity.allFinite() || !(velocity.norm() > 0))
    throw Error("flight line: the start must be finite and the velocity finite and non-zero");
  const Eigen::Vector3d down = -up.normalized();
  if (std::abs(velocity.normalized().dot(down)) > 1 - 1e-9)
    throw Error("flight line: the velocity is vertical; a track frame needs a horizontal direction");
  world_from_track_ = world_from_track(velocity, down);
}

std::optional<PlatformPose> FlightLine::pose(double t) const {
  if (!std::isfinite(t)) return std::nullopt;
  return PlatformPose{start_ + t * velocity_, world_from_track_ * pointing_.track_from_body(t)};
}

CircularOrbit::CircularOrbit(const OrbitSpec& spec) : spec_(spec) {
  if (!(spec.altitude_m > 0) || !std::isfinite(spec.altitude_m))
    throw Error("orbit: the altitude must be positive, got " + std::to_string(spec.altitude_m));
  if (!(spec.inclination_deg > 0 && spec.inclination_deg < 180))
    throw Error("orbit: the inclination must lie in (0, 180) degrees, got " + std::to_string(spec.inclination_deg));
  p0_ = geo::ecef_from_geodetic({spec.over_lat_deg, spec.over_lon_deg, spec.altitude_m});
  radius_ = p0_.norm();
  p0_ /= radius_;
  mean_motion_ = std::sqrt(GeographicLib::Constants::WGS84_GM() / (radius_ * radius_ * radius_));
  earth_rate_ = GeographicLib::Constants::WGS84_omega();
  if (spec.local_time_of_node_h) {
    plane_from_node_time();
    return;
  }
  // The direction of motion at t = 0, at azimuth β from the local (geocentric) north: the orbit's normal
  // n = p0 × q has n·z = cos φ sin β, which must be cos i (φ the geocentric latitude of p0).
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const double sin_phi = p0_.z(), cos_phi = std::sqrt(std::max(0.0, 1 - sin_phi * sin_phi));
  if (cos_phi < 1e-9) throw Error("orbit: a pass over a pole is not supported");
  const double sin_beta = std::cos(spec.inclination_deg * kDeg) / cos_phi;
  if (std::abs(sin_beta) > 1)
    throw Error("orbit: an inclination of " + std::to_string(spec.inclination_deg) +
                " deg never reaches latitude " + std::to_string(spec.over_lat_deg) + " deg");
  const double cos_beta = (spec.ascending ? 1 : -1) * std::sqrt(std::max(0.0, 1 - sin_beta * sin_beta));
  const Eigen::Vector3d north = (z - sin_phi * p0_) / cos_phi, east = z.cross(p0_) / cos_phi;
  q0_ = (cos_beta * north + sin_beta * east).normalized();
}

void CircularOrbit::plane_from_node_time() {
  const double lt = *spec_.local_time_of_node_h;
  if (!(lt >= 0 && lt < 24)) throw Error("orbit: the local time of the node must lie in [0, 24) hours");
  const sun::UtcTime epoch = sun::parse_time(spec_.epoch_utc);
  const double i = spec_.inclination_deg * kDeg;
  // Argument of latitude at t = 0: on the pass's half of the orbit, at the geocentric latitude of `over`.
  const double sin_u = p0_.z() / std::sin(i);
  if (std::abs(sin_u) > 1)
    throw Error("orbit: an inclination of " + std::to_string(spec_.inclination_deg) + " deg never reaches latitude " +
                std::to_string(spec_.over_lat_deg) + " deg");
  const double u0 = spec_.ascending ? std::asin(sin_u) : M_PI - std::asin(sin_u);
  const double node_u = spec_.ascending ? 0 : M_PI;  // the node this pass crosses
  const double t_node = std::remainder(node_u - u0, 2 * M_PI) / mean_motion_;
  // The node's longitude when it is crossed: the subsolar point's plus 15 degrees an hour after noon; in the
  // inertial axes (those of ECEF at t = 0) the Earth has turned by ω·t_node by then.
  const Eigen::Vector3d sun_dir = sun::geocentric_sun(epoch, t_node).toward_ecef;
  const double node_longitude = std::atan2(sun_dir.y(), sun_dir.x()) + (lt - 12) * 15 * kDeg + earth_rate_ * t_node;
  const double raan = spec_.ascending ? node_longitude : node_longitude + M_PI;
  const Eigen::Vector3d n(std::cos(raan), std::sin(raan), 0);
  const Eigen::Vector3d m(-std::sin(raan) * std::cos(i), std::cos(raan) * std::cos(i), std::sin(i));
  const Eigen::Vector3d over = p0_;
  p0_ = std::cos(u0) * n + std::sin(u0) * m;
  q0_ = -std::sin(u0) * n + std::cos(u0) * m;
  cross_track_m_ = geo::ecef_from_geodetic({spec_.over_lat_deg, spec_.over_lon_deg, 0}).norm() *
                   std::acos(std::clamp(over.dot(p0_), -1.0, 1.0));
}

CircularOrbit::State CircularOrbit::state(double t) const {
  const Eigen::AngleAxisd earth(-earth_rate_ * t, Eigen::Vector3d::UnitZ());  // ECEF(t) from ECEF(0)
  const double u = mean_motion_ * t;
  const Eigen::Vector3d position = earth * (radius_ * (std::cos(u) * p0_ + std::sin(u) * q0_));
  const Eigen::Vector3d inertial = earth * (radius_ * mean_motion_ * (-std::sin(u) * p0_ + std::cos(u) * q0_));
  return {position, inertial, inertial - Eigen::Vector3d(0, 0, earth_rate_).cross(position)};
}

std::optional<PlatformPose> CircularOrbit::pose(double t) const {
  if (!std::isfinite(t)) return std::nullopt;
  const State s = state(t);
  const Eigen::Vector3d& forward = spec_.yaw_steering ? s.ground_velocity : s.inertial_velocity;
  return PlatformPose{s.position, world_from_track(forward, -s.position) * spec_.pointing.track_from_body(t)};
}

Eigen::Vector3d CircularOrbit::ground_velocity(double t) const { return state(t).ground_velocity; }

SampledTrajectory::SampledTrajectory(std::vector<TrajectorySample> samples, Coordinates coordinates, int order,
                                     const std::string& where)
    : samples_(std::move(samples)), coordinates_(coordinates), order_(order) {
  if (samples_.size() < 2) throw Error(where + ": a trajectory needs at least 2 samples");
  if (order < 2 || order > 16) throw Error(where + ": interpolation_order must be 2..16, got " + std::to_string(order));
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const auto& s = samples_[i];
    const std::string at = where + ": sample " + std::to_string(i + 1);
    if (!std::isfinite(s.t) || !s.position.allFinite()) throw Error(at + ": time and position must be finite");
    if (i > 0 && !(s.t > samples_[i - 1].t))
      throw Error(at + ": times must increase strictly (t = " + std::to_string(s.t) + " after " +
                  std::to_string(samples_[i - 1].t) + ")");
    const double norm = s.world_from_body.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1) > 1e-6)
      throw Error(at + ": attitude: expected a unit quaternion, its norm is " + std::to_string(norm));
    samples_[i].world_from_body.normalize();
  }
  order_ = std::min<int>(order_, int(samples_.size()));
}

std::optional<std::pair<double, double>> SampledTrajectory::time_range() const {
  return std::make_pair(samples_.front().t, samples_.back().t);
}

std::optional<PlatformPose> SampledTrajectory::pose(double t) const {
  if (!(t >= samples_.front().t && t <= samples_.back().t)) return std::nullopt;
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](double v, const TrajectorySample& s) { return v < s.t; });
  const std::size_t hi = std::min<std::size_t>(std::size_t(after - samples_.begin()), samples_.size() - 1);
  const std::size_t lo = hi - 1;
  // Lagrange over a window of order_ samples around [lo, hi], kept inside the samples.
  const std::ptrdiff_t n = samples_.size(), k = order_;
  std::ptrdiff_t first = std::ptrdiff_t(lo) - (k - 2) / 2;
  first = std::clamp<std::ptrdiff_t>(first, 0, n - k);
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  for (std::ptrdiff_t i = first; i < first + k; ++i) {
    double weight = 1;
    for (std::ptrdiff_t j = first; j < first + k; ++j)
      if (j != i) weight *= (t - samples_[j].t) / (samples_[i].t - samples_[j].t);
    position += weight * samples_[i].position;
  }
  const double f = (t - samples_[lo].t) / (samples_[hi].t - samples_[lo].t);
  const Eigen::Quaterniond q = samples_[lo].world_from_body.slerp(f, samples_[hi].world_from_body);
  return PlatformPose{position, q.normalized()};
}

}  // namespace umbra::platform
