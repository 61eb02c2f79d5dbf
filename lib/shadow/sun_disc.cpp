#include "shadow/sun_disc.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::shadow {

void check_sun_disc(const SunDisc& disc) {
  if (!(disc.diameter_deg >= 0 && disc.diameter_deg <= 5))
    throw Error("sun disc: the diameter must be in [0, 5] degrees (the real sun's is 0.53), got " +
                std::to_string(disc.diameter_deg));
  if (disc.rays < 4 || disc.rays > 1024) throw Error("sun disc: rays must be in [4, 1024], got " + std::to_string(disc.rays));
}

double visible_share(const raycast::Scene& scene, const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                     const Eigen::Vector3d& toward_sun, double offset, const SunDisc& disc, bool centre_blocked,
                     std::size_t& rays_cast) {
  if (disc.is_point()) return centre_blocked ? 0.0 : 1.0;
  const double radius = std::tan(0.5 * disc.diameter_deg * M_PI / 180);
  const Eigen::Vector3d u = toward_sun.unitOrthogonal(), v = toward_sun.cross(u);
  auto seen = [&](double r, double angle) {
    ++rays_cast;
    const Eigen::Vector3d d = (toward_sun + r * (std::cos(angle) * u + std::sin(angle) * v)).normalized();
    return d.dot(normal) > 0 && !blocked_toward_sun(scene, point, normal, d, offset);
  };
  int rim_seen = 0;
  for (int k = 0; k < 4; ++k) rim_seen += seen(radius, 0.5 * M_PI * k) ? 1 : 0;
  if (rim_seen == 4 && !centre_blocked) return 1.0;
  if (rim_seen == 0 && centre_blocked) return 0.0;
  // Sunflower: equal areas of the disc per ray, no two rays on one ring.
  const double golden = M_PI * (3 - std::sqrt(5.0));
  int visible = 0;
  for (int k = 0; k < disc.rays; ++k) visible += seen(radius * std::sqrt((k + 0.5) / disc.rays), golden * k) ? 1 : 0;
  return double(visible) / disc.rays;
}

}  // namespace umbra::shadow
