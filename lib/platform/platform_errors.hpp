#pragma once
// Trajectory and attitude errors of a platform (the paper's "trajectory errors of the airplane"): per axis a bias,
// a sum of sinusoids (jitter, oscillations of the structure) and a random walk (drift), all reproducible from a
// seed on every machine (the generator and the normal deviates are written here, not left to the standard
// library's unspecified distributions).
#include <cstdint>
#include <memory>
#include <vector>

#include "platform/trajectory.hpp"

namespace umbra::platform {

struct Sinusoid {
  double amplitude = 0;  // µrad for angles, m for positions
  double frequency_hz = 0;
  double phase_deg = 0;
};

struct ErrorSignal {
  double bias = 0;
  std::vector<Sinusoid> sinusoids;
  double random_walk = 0;  // standard deviation after one second (per √s)
  bool any() const { return bias != 0 || !sinusoids.empty() || random_walk != 0; }
};

struct PlatformErrors {
  std::uint64_t seed = 1;
  ErrorSignal roll, pitch, yaw;     // µrad, about the body axes
  ErrorSignal along, across, down;  // m, along the nominal body axes (x forward, y right, z down)
  double walk_step_s = 1e-3;        // spacing of the random walks' knots (linear between them)
  bool any() const;
};

// One realisation of an error signal over [begin, end]: the walk starts at 0 at `begin` and holds its end
// values outside.
class ErrorRealisation {
 public:
  ErrorRealisation() = default;
  ErrorRealisation(const ErrorSignal& signal, std::uint64_t seed, double begin, double end, double step);
  double at(double t) const;

 private:
  ErrorSignal signal_;
  double begin_ = 0, step_ = 1;
  std::vector<double> walk_;
};

// The nominal trajectory with the errors added: attitude world_from_body · Rz(δyaw)·Ry(δpitch)·Rx(δroll),
// position + δ along the nominal body axes. The random walks are realised over [begin, end].
class PerturbedTrajectory final : public Trajectory {
 public:
  PerturbedTrajectory(std::shared_ptr<const Trajectory> nominal, const PlatformErrors& errors, double begin, double end);
  std::optional<PlatformPose> pose(double t) const override;
  Coordinates coordinates() const override { return nominal_->coordinates(); }
  std::optional<std::pair<double, double>> time_range() const override { return nominal_->time_range(); }
  // The angles (roll, pitch, yaw; radians) and offsets (m) at t.
  Eigen::Vector3d angles_rad(double t) const;
  Eigen::Vector3d offset_m(double t) const;
  const Trajectory& nominal() const { return *nominal_; }

 private:
  std::shared_ptr<const Trajectory> nominal_;
  ErrorRealisation roll_, pitch_, yaw_, along_, across_, down_;
};

}  // namespace umbra::platform
