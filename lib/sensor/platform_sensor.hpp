#pragma once
// A sensor on a moving platform (seed §2.2): a focal plane (camera/focal_plane.hpp) carried along a trajectory
// (platform/). Each image row is taken at its own time (a pushbroom line, or a rolling shutter's row), so
// ray(pixel) follows time of the row -> platform pose -> detector point with its offset -> lens field -> ray,
// exactly; a fractional row is a time inside the line's integration, so supersampling a pixel integrates over
// the detector's footprint and the platform's motion (motion blur). project(point) solves for the time.
#include <memory>

#include "camera/focal_plane.hpp"
#include "platform/trajectory.hpp"
#include "sensor/sensor.hpp"

namespace umbra::sensor {

struct ProjectionReport {
  enum class Status { Imaged, NotImaged, NotUnique, NoConvergence };
  Status status = Status::NotImaged;
  Eigen::Vector2d pixel{NAN, NAN};
  int iterations = 0;
  double residual_px = NAN;  // of the focal-plane equations at the solution
  const char* status_name() const;
};

class PlatformSensor final : public Sensor {
 public:
  // `scene_from_platform`: the trajectory's coordinates (scene or ECEF) in the scene's frame. Row r is taken at
  // start_time_s + r · line period.
  PlatformSensor(camera::FocalPlane focal_plane, std::shared_ptr<const platform::Trajectory> trajectory,
                 const Rigid3& scene_from_platform, int lines, double start_time_s);
  int width() const override { return focal_plane_.width(); }
  int height() const override { return lines_; }
  std::optional<WorldRay> ray(const Eigen::Vector2d& pixel) const override;
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& x_world) const override;
  std::optional<double> axial_depth(const WorldRay&, double) const override { return std::nullopt; }

  // project() with how it went. A point is imaged when the focal-plane equations have one solution inside the
  // image; two solutions (a platform that looks at the point twice) are NotUnique.
  ProjectionReport project_report(const Eigen::Vector3d& x_world) const;
  // The same from a guess of the pixel (a neighbour's, or the perturbed image's): Newton from there, the full
  // search only when that does not land on the guess's detector array inside the image.
  ProjectionReport project_report_near(const Eigen::Vector3d& x_world, const Eigen::Vector2d& guess) const;
  std::optional<Eigen::Vector2d> project_near(const Eigen::Vector3d& x_world, const Eigen::Vector2d& guess) const override;
  // From the rays beside the pixel: a pushbroom's projection is the search, its rays are direct. Both rays are
  // taken a quarter line on, from one pose: the pose (trajectory and attitude) is most of a ray's cost, and the
  // footprint is smooth over a pixel.
  Eigen::Matrix2d footprint_on_plane(const Eigen::Vector2d& pixel, const Eigen::Vector3d& x, const Eigen::Vector3d& normal,
                                     const Eigen::Vector3d& u, const Eigen::Vector3d& v, double) const override;
  double time_of_row(double row) const { return start_time_s_ + focal_plane_.time_of_row(row); }
  double start_time_s() const { return start_time_s_; }
  const camera::FocalPlane& focal_plane() const { return focal_plane_; }
  // The sensor's pose (sensor frame to scene) at time t; nothing outside the trajectory's time range.
  std::optional<Rigid3> scene_from_sensor(double t) const;

 private:
  struct Residual {
    Eigen::Vector2d mm;  // ideal point of the detector minus the ideal image of the point
    bool valid = false;
  };
  Residual residual(const Eigen::Vector3d& x_world, int array, const Eigen::Vector2d& pixel) const;
  // The ray through a detector point from the sensor at this pose.
  WorldRay ray_through(const Rigid3& scene_from_sensor, const camera::FocalPlane::DetectorPoint& point) const {
    return {scene_from_sensor.translation, scene_from_sensor.rotation * focal_plane_.direction(focal_plane_.ideal(point))};
  }
  ProjectionReport solve(const Eigen::Vector3d& x_world, int array, Eigen::Vector2d start) const;
  std::vector<double> along_track_roots(const Eigen::Vector3d& x_world, int array) const;

  camera::FocalPlane focal_plane_;
  std::shared_ptr<const platform::Trajectory> trajectory_;
  Rigid3 scene_from_platform_;
  int lines_;
  double start_time_s_;
};

// The time at which a line sensor's array `array` (its middle) sees `x_world`, searched over [t_lo, t_hi];
// nothing when it does not within them. For centring an acquisition on a point.
std::optional<double> time_seeing(const camera::FocalPlane& focal_plane, const platform::Trajectory& trajectory,
                                  const Rigid3& scene_from_platform, const Eigen::Vector3d& x_world, double t_lo,
                                  double t_hi);

}  // namespace umbra::sensor
