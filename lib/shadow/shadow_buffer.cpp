#include "shadow/shadow_buffer.hpp"

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.hpp"

namespace umbra::shadow {

double shadow_ray_offset(const mesh::TriangleMesh& mesh, double relative_offset) {
  // The offset scales with the scene, and with the magnitude of its coordinates around the ray caster's origin.
  const auto [lo, hi] = mesh.bounds();
  return relative_offset * std::max((hi - lo).norm(), 1e-12);
}

ShadowBuffer render_shadow_buffer(const raycast::Scene& scene, const sensor::Sensor& sensor,
                                  const Eigen::Vector3d& toward_sun, const ShadowOptions& options) {
  if (!(std::abs(toward_sun.norm() - 1) < 1e-6)) throw Error("shadow buffer: the sun direction must be a unit vector");
  const auto start = std::chrono::steady_clock::now();
  const int w = sensor.width(), h = sensor.height();
  ShadowBuffer out;
  out.delta_cos = Image<float>(w, h, 1, 1.f);
  out.cos_incidence = Image<float>(w, h, 1, NAN);
  out.mask = Image<std::uint8_t>(w, h, 1, kNoModel);
  out.cos_up = Image<float>(w, h, 1, NAN);
  out.ids = Image<std::uint32_t>(w, h, 1, 0);
  const Eigen::Vector3d up = options.up.normalized();
  out.offset = shadow_ray_offset(scene.mesh(), options.relative_offset);
  std::atomic<std::size_t> rays{0};
  tbb::parallel_for(0, h, [&](int y) {
    std::size_t local_rays = 0;
    for (int x = 0; x < w; ++x) {
      const auto ray = sensor.ray({x + 0.5, y + 0.5});
      if (!ray) continue;
      const auto hit = scene.intersect(ray->origin, ray->direction);
      if (!hit) continue;
      out.ids.at(x, y) = hit->face + 1;
      // The normal that faces the viewer: a face seen from behind is lit from the side the viewer sees.
      Eigen::Vector3d normal = hit->geometric_normal;
      if (normal.dot(ray->direction) > 0) normal = -normal;
      const double cosine = normal.dot(toward_sun);
      out.cos_incidence.at(x, y) = float(cosine);
      out.cos_up.at(x, y) = float(normal.dot(up));
      if (cosine <= 0) {
        out.delta_cos.at(x, y) = 0;
        out.mask.at(x, y) = kAttached;
        continue;
      }
      const Eigen::Vector3d point = ray->origin + hit->distance * ray->direction;
      ++local_rays;
      if (blocked_toward_sun(scene, point, normal, toward_sun, out.offset)) {
        out.delta_cos.at(x, y) = 0;
        out.mask.at(x, y) = kCast;
      } else {
        out.delta_cos.at(x, y) = float(cosine);
        out.mask.at(x, y) = kLit;
      }
    }
    rays += local_rays;
  });
  out.shadow_rays = rays;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace umbra::shadow
