#include "sensor/ray_height.hpp"

#include <cmath>

namespace umbra::sensor {

std::optional<Eigen::Vector3d> point_at_height(const WorldRay& ray, const geo::Frame& frame, double h) {
  constexpr int kMaxIterations = 60;
  auto height = [&](double s) { return frame.geodetic_from_local(ray.origin + s * ray.direction).h_m - h; };
  double s0 = 0, h0 = height(0);
  double s1 = 1000, h1 = height(s1);
  for (int i = 0; i < kMaxIterations; ++i) {
    if (std::abs(h1) < 1e-6) return ray.origin + s1 * ray.direction;
    if (!(std::abs(h1 - h0) > 0)) return std::nullopt;
    const double s2 = s1 - h1 * (s1 - s0) / (h1 - h0);
    if (!std::isfinite(s2)) return std::nullopt;
    s0 = s1, h0 = h1, s1 = s2, h1 = height(s2);
  }
  return std::nullopt;
}

}  // namespace umbra::sensor
