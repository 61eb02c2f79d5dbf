#include "shadow/shadow_buffer.hpp"

#include <tbb/parallel_for.h>

#include <array>
#include <atomic>
#include <optional>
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
  check_sun_disc(options.sun_disc);
  const auto start = std::chrono::steady_clock::now();
  const int w = sensor.width(), h = sensor.height();
  ShadowBuffer out;
  out.delta_cos = Image<float>(w, h, 1, 1.f);
  out.cos_incidence = Image<float>(w, h, 1, NAN);
  out.mask = Image<std::uint8_t>(w, h, 1, kNoModel);
  out.cos_up = Image<float>(w, h, 1, NAN);
  out.ids = Image<std::uint32_t>(w, h, 1, 0);
  out.depth = Image<float>(w, h, 1, NAN);
  const Eigen::Vector3d up = options.up.normalized();
  out.offset = shadow_ray_offset(scene.mesh(), options.relative_offset);
  std::atomic<std::size_t> rays{0};
  const Image<std::uint8_t>* only = options.cast_only;
  if (only && (only->width != w || only->height != h)) throw Error("shadow buffer: the mask of pixels to cast has another size");
  auto wanted = [&](int x, int y) { return x < w && (!only || only->at(x, y)); };
  // Per row, packets of 16 pixels: their primary rays, then one occlusion ray toward the sun per front-lit hit.
  tbb::parallel_for(0, h, [&](int y) {
    std::size_t local_rays = 0;
    for (int x0 = 0; x0 < w; x0 += 16) {
      if (only) {
        bool any = false;
        for (int l = 0; l < 16 && !any; ++l) any = wanted(x0 + l, y);
        if (!any) continue;
      }
      std::array<Eigen::Vector3d, 16> origins, directions, points, normals;
      std::array<bool, 16> valid{}, lit_side{}, blocked{};
      std::array<std::optional<raycast::Hit>, 16> hits;
      std::array<Eigen::Vector2d, 16> pixels;
      std::array<bool, 16> asked{};
      std::array<std::optional<sensor::WorldRay>, 16> rays;
      for (int l = 0; l < 16; ++l) pixels[l] = {x0 + l + 0.5, y + 0.5}, asked[l] = wanted(x0 + l, y);
      sensor.rays(pixels.data(), asked.data(), 16, rays.data());
      for (int l = 0; l < 16; ++l) {
        const auto& ray = rays[l];
        valid[l] = bool(ray);
        origins[l] = ray ? ray->origin : Eigen::Vector3d::Zero();
        directions[l] = ray ? ray->direction : Eigen::Vector3d::UnitZ();
      }
      scene.intersect16(origins, directions, valid, hits);
      for (int l = 0; l < 16; ++l) {
        if (!hits[l]) continue;
        const int x = x0 + l;
        out.ids.at(x, y) = hits[l]->face + 1;
        out.depth.at(x, y) = float(hits[l]->distance);
        // The normal that faces the viewer: a face seen from behind is lit from the side the viewer sees.
        normals[l] = hits[l]->geometric_normal;
        if (normals[l].dot(directions[l]) > 0) normals[l] = -normals[l];
        const double cosine = normals[l].dot(toward_sun);
        out.cos_incidence.at(x, y) = float(cosine);
        out.cos_up.at(x, y) = float(normals[l].dot(up));
        if (cosine <= 0) {
          out.delta_cos.at(x, y) = 0;
          out.mask.at(x, y) = kAttached;
          continue;
        }
        lit_side[l] = true;
        ++local_rays;
        points[l] = origins[l] + hits[l]->distance * directions[l];
      }
      blocked_toward_sun16(scene, points, normals, lit_side, toward_sun, out.offset, blocked);
      for (int l = 0; l < 16; ++l) {
        if (!lit_side[l]) continue;
        const int x = x0 + l;
        const double share = visible_share(scene, points[l], normals[l], toward_sun, out.offset, options.sun_disc,
                                           blocked[l], local_rays);
        out.delta_cos.at(x, y) = float(share * out.cos_incidence.at(x, y));
        out.mask.at(x, y) = sun_class(share);
      }
    }
    rays += local_rays;
  });
  out.shadow_rays = rays;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

raycast::ItemBuffer item_buffer_of(const ShadowBuffer& shadows) {
  raycast::ItemBuffer buffer;
  buffer.ids = shadows.ids;
  buffer.depth = shadows.depth;
  buffer.rays = shadows.ids.pixels.size();
  return buffer;
}

}  // namespace umbra::shadow
