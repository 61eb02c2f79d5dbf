#pragma once
// Where a sensor's platform is and how it is turned, as a function of time (seconds from the platform's own
// epoch): an aircraft on a straight flight line, a satellite on a circular orbit, or samples from a file
// (ephemeris and attitude). Body axes are the aerospace ones: x forward along the track, y to the right, z down
// (toward nadir); attitudes are world_from_body. Pointing turns the body from the track frame by yaw, pitch and
// roll (world_from_body = world_from_track · Rz(yaw) · Ry(pitch) · Rx(roll)): pitch > 0 looks forward, roll > 0
// looks left.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace umbra::platform {

// The coordinates a trajectory's positions and attitudes are in: the scene's frame, or Earth-centred Earth-fixed
// (orbits, ephemerides), which the sensor puts in the scene through the frame file.
enum class Coordinates { Scene, Ecef };

struct PlatformPose {
  Eigen::Vector3d position;
  Eigen::Quaterniond world_from_body;
};

// Angles at t = 0 and their rates (an agile satellite steering during an acquisition).
struct Pointing {
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double roll_rate_deg_s = 0, pitch_rate_deg_s = 0, yaw_rate_deg_s = 0;
  Eigen::Quaterniond track_from_body(double t = 0) const;
  bool steered() const { return roll_rate_deg_s != 0 || pitch_rate_deg_s != 0 || yaw_rate_deg_s != 0; }
};

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // Nothing outside the time range a trajectory has (samples from a file): an ephemeris is not extrapolated.
  virtual std::optional<PlatformPose> pose(double t) const = 0;
  virtual Coordinates coordinates() const = 0;
  // The times the trajectory is defined on; nothing when it has no end (a flight line, an orbit).
  virtual std::optional<std::pair<double, double>> time_range() const { return std::nullopt; }
};

// Constant velocity from `start` (the position at t = 0), level flight along `heading` in the scene's
// horizontal plane (up: the frame's up); the track frame's x is the velocity, z is down.
class FlightLine final : public Trajectory {
 public:
  FlightLine(const Eigen::Vector3d& start, const Eigen::Vector3d& velocity, const Eigen::Vector3d& up,
             const Pointing& pointing);
  std::optional<PlatformPose> pose(double t) const override;
  Coordinates coordinates() const override { return Coordinates::Scene; }
  const Eigen::Vector3d& velocity() const { return velocity_; }

 private:
  Eigen::Vector3d start_, velocity_;
  Eigen::Quaterniond world_from_track_;
  Pointing pointing_;
};

// A circular Keplerian orbit (WGS84's GM) in ECEF, with the Earth turning under it at WGS84's rate (both from
// GeographicLib). At t = 0 the satellite is `altitude` above the ellipsoid at `over`, on the ellipsoid normal; the
// orbit's plane has the given inclination, crossing that latitude northbound (ascending) or southbound. The track
// frame: z toward the geocentre, x along the velocity (inertial, or relative to the ground with yaw steering, so
// that the detector line stays across the ground track).
//
// Or, as mission planning gives it: the local solar time of the pass's own node (descending or ascending) at a UTC
// epoch. The plane then follows from the sun (ERFA, lib/sun); at t = 0 the satellite crosses the latitude of
// `over` on that pass, wherever the Earth has turned it (cross_track_m() says how far from `over`).
struct OrbitSpec {
  double over_lat_deg = 0, over_lon_deg = 0;
  std::optional<double> local_time_of_node_h;  // apparent local solar time, hours
  std::string epoch_utc;                       // ISO 8601, with local_time_of_node_h
  double altitude_m = 0;
  double inclination_deg = 98;
  bool ascending = false;
  bool yaw_steering = true;
  Pointing pointing;
};

class CircularOrbit final : public Trajectory {
 public:
  explicit CircularOrbit(const OrbitSpec& spec);  // throws umbra::Error when the orbit cannot pass over `over`
  std::optional<PlatformPose> pose(double t) const override;
  Coordinates coordinates() const override { return Coordinates::Ecef; }
  double period_s() const { return 2 * M_PI / mean_motion_; }
  // Ground distance from `over` to the point below the satellite at t = 0 (0 unless planned from a node time).
  double cross_track_m() const { return cross_track_m_; }
  double radius_m() const { return radius_; }
  // Velocity in ECEF (relative to the ground), m/s.
  Eigen::Vector3d ground_velocity(double t) const;

 private:
  struct State {
    Eigen::Vector3d position, inertial_velocity, ground_velocity;  // in ECEF at t
  };
  State state(double t) const;
  OrbitSpec spec_;
  void plane_from_node_time();
  double radius_, mean_motion_, earth_rate_, cross_track_m_ = 0;
  Eigen::Vector3d p0_, q0_;  // unit: the position at t = 0 and the direction of motion, in the plane
};

struct TrajectorySample {
  double t;
  Eigen::Vector3d position;
  Eigen::Quaterniond world_from_body;
};

// Positions by Lagrange interpolation over the `order` samples nearest in time (a window kept inside the
// samples), attitudes by slerp between the two samples around t; nothing outside the first and last time.
class SampledTrajectory final : public Trajectory {
 public:
  // Throws umbra::Error (prefixed with `where`) for fewer than 2 samples, times not strictly increasing,
  // non-finite values or quaternions that are not unit (within 1e-6).
  SampledTrajectory(std::vector<TrajectorySample> samples, Coordinates coordinates, int order,
                    const std::string& where);
  std::optional<PlatformPose> pose(double t) const override;
  Coordinates coordinates() const override { return coordinates_; }
  std::optional<std::pair<double, double>> time_range() const override;

 private:
  std::vector<TrajectorySample> samples_;
  Coordinates coordinates_;
  int order_;
};

}  // namespace umbra::platform
