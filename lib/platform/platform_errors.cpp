#include "platform/platform_errors.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/random.hpp"

namespace umbra::platform {

namespace {

constexpr std::size_t kMaxKnots = 50'000'000;

}  // namespace

bool PlatformErrors::any() const {
  return roll.any() || pitch.any() || yaw.any() || along.any() || across.any() || down.any();
}

ErrorRealisation::ErrorRealisation(const ErrorSignal& signal, std::uint64_t seed, double begin, double end, double step)
    : signal_(signal), begin_(begin), step_(step) {
  if (signal.random_walk == 0) return;
  if (!(step > 0) || !(end >= begin) || !std::isfinite(end - begin))
    throw Error("platform errors: a random walk needs a finite time span and a positive step");
  const double knots = std::ceil((end - begin) / step) + 1;
  if (knots > double(kMaxKnots))
    throw Error("platform errors: the random walk over " + shown(end - begin) + " s at a step of " +
                std::to_string(step) + " s needs more than " + std::to_string(kMaxKnots) + " knots");
  NormalDeviates normal(seed);
  const double increment = signal.random_walk * std::sqrt(step);
  walk_.assign(std::max<std::size_t>(2, std::size_t(knots)), 0.0);
  for (std::size_t i = 1; i < walk_.size(); ++i) walk_[i] = walk_[i - 1] + increment * normal.next();
}

double ErrorRealisation::at(double t) const {
  double v = signal_.bias;
  for (const auto& s : signal_.sinusoids)
    v += s.amplitude * std::sin(2 * M_PI * s.frequency_hz * t + s.phase_deg * M_PI / 180);
  if (!walk_.empty()) {
    const double x = std::clamp((t - begin_) / step_, 0.0, double(walk_.size() - 1));
    const std::size_t i = std::min(std::size_t(x), walk_.size() - 2);
    const double f = x - double(i);
    v += (1 - f) * walk_[i] + f * walk_[i + 1];
  }
  return v;
}

PerturbedTrajectory::PerturbedTrajectory(std::shared_ptr<const Trajectory> nominal, const PlatformErrors& errors,
                                         double begin, double end)
    : nominal_(std::move(nominal)) {
  // Each axis its own stream, so that adding an error on one axis leaves the others' realisations as they were.
  auto realise = [&](const ErrorSignal& s, std::uint64_t axis) {
    return ErrorRealisation(s, errors.seed * 6 + axis, begin, end, errors.walk_step_s);
  };
  roll_ = realise(errors.roll, 0);
  pitch_ = realise(errors.pitch, 1);
  yaw_ = realise(errors.yaw, 2);
  along_ = realise(errors.along, 3);
  across_ = realise(errors.across, 4);
  down_ = realise(errors.down, 5);
}

Eigen::Vector3d PerturbedTrajectory::angles_rad(double t) const {
  return 1e-6 * Eigen::Vector3d(roll_.at(t), pitch_.at(t), yaw_.at(t));
}

Eigen::Vector3d PerturbedTrajectory::offset_m(double t) const {
  return Eigen::Vector3d(along_.at(t), across_.at(t), down_.at(t));
}

std::optional<PlatformPose> PerturbedTrajectory::pose(double t) const {
  auto p = nominal_->pose(t);
  if (!p) return std::nullopt;
  const Eigen::Vector3d a = angles_rad(t);
  p->position += p->world_from_body * offset_m(t);
  p->world_from_body = (p->world_from_body * Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
                           .normalized();
  return p;
}

}  // namespace umbra::platform
