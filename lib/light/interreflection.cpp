#include "light/interreflection.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

std::vector<float> albedo_on_grid(const SurfaceGrid& grid, const mesh::TriangleMesh& mesh,
                                  const std::vector<AlbedoView>& views, int channels, const Eigen::Vector3d& up) {
  const auto k = std::size_t(channels);
  const std::size_t n = grid.size();
  std::vector<double> sum(n * k, 0.0);
  std::vector<std::uint32_t> seen(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.faces(), 256), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const int res = grid.resolution[f];
      const auto& t = mesh.faces[f];
      const Eigen::Vector3d centre = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3;
      for (int j = 0; j <= res; ++j)
        for (int i = 0; i + j <= res; ++i) {
          // A little inside the face, so that a corner sample is looked up on its own face.
          const Eigen::Vector3d p = grid.position(mesh, f, i, j) * 0.98 + centre * 0.02;
          const std::size_t s = grid.index(f, i, j);
          for (const auto& v : views) {
            const auto pixel = v.sensor->project(p);
            if (!pixel) continue;
            const int x = int(std::floor(pixel->x())), y = int(std::floor(pixel->y()));
            if (x < 0 || y < 0 || x >= v.ids->width || y >= v.ids->height || v.ids->at(x, y) != f + 1) continue;
            bool finite = true;
            for (int c = 0; c < channels; ++c) finite &= std::isfinite(v.albedo->at(x, y, c % v.albedo->channels));
            if (!finite) continue;
            for (int c = 0; c < channels; ++c) sum[s * k + std::size_t(c)] += v.albedo->at(x, y, c % v.albedo->channels) / v.scale;
            ++seen[s];
          }
        }
    }
  });
  std::vector<double> global(k, 0.0);
  std::size_t global_count = 0;
  std::vector<float> out(n * k, 0.0f);
  std::vector<std::vector<double>> face_mean(grid.faces());
  for (std::size_t f = 0; f < grid.faces(); ++f) {
    std::vector<double> m(k, 0.0);
    std::size_t count = 0;
    for (std::size_t s = grid.first[f]; s < grid.first[f + 1]; ++s) {
      if (!seen[s]) continue;
      for (std::size_t c = 0; c < k; ++c) m[c] += sum[s * k + c] / seen[s];
      ++count;
    }
    if (count) {
      for (std::size_t c = 0; c < k; ++c) {
        m[c] /= double(count);
        global[c] += m[c] * double(count);
      }
      global_count += count;
      face_mean[f] = m;
    }
  }
  for (auto& g : global) g = global_count ? g / double(global_count) : 0.2;
  // A face no view sees takes the mean of the seen faces of its object that face the same way (a hidden wall
  // is more like the building's other walls than like the whole scene), else of its object, else the scene's.
  std::map<std::pair<std::uint32_t, int>, std::pair<std::vector<double>, double>> by_kind;
  auto kind_of = [&](std::size_t f) {
    const double z = mesh.face_normal(f).dot(up);
    return std::pair{mesh.object_ids.empty() ? 0u : mesh.object_ids[f], z > 0.7 ? 1 : z < -0.7 ? -1 : 0};
  };
  for (std::size_t f = 0; f < grid.faces(); ++f) {
    if (face_mean[f].empty()) continue;
    const double area = mesh.face_area(f);
    for (const auto& key : {kind_of(f), std::pair{kind_of(f).first, 2}}) {
      auto& [total, weight] = by_kind[key];
      total.resize(k, 0.0);
      for (std::size_t c = 0; c < k; ++c) total[c] += area * face_mean[f][c];
      weight += area;
    }
  }
  for (std::size_t f = 0; f < grid.faces(); ++f) {
    if (!face_mean[f].empty()) continue;
    for (const auto& key : {kind_of(f), std::pair{kind_of(f).first, 2}}) {
      const auto it = by_kind.find(key);
      if (it == by_kind.end() || !(it->second.second > 0)) continue;
      face_mean[f].resize(k);
      for (std::size_t c = 0; c < k; ++c) face_mean[f][c] = it->second.first[c] / it->second.second;
      break;
    }
  }
  for (std::size_t f = 0; f < grid.faces(); ++f)
    for (std::size_t s = grid.first[f]; s < grid.first[f + 1]; ++s)
      for (std::size_t c = 0; c < k; ++c) {
        const double value = seen[s] ? sum[s * k + c] / seen[s] : !face_mean[f].empty() ? face_mean[f][c] : global[c];
        out[s * k + c] = float(std::clamp(value, 0.0, 1.0));
      }
  return out;
}

namespace {

// The bounced light at every sample from `outgoing` (samples × channels, ρ·irradiance): the cosine-weighted mean
// over the sample's rays of what the hit ones see (rays that leave the model bring no bounced light).
std::vector<float> gather(const SkyField& sky, const std::vector<float>& outgoing, int channels) {
  const auto k = std::size_t(channels);
  std::vector<float> out(sky.grid.size() * k, 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sky.grid.size(), 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    std::vector<double> total(k);
    for (std::size_t s = range.begin(); s != range.end(); ++s) {
      std::fill(total.begin(), total.end(), 0.0);
      for (std::size_t h = sky.hits_first[s]; h < sky.hits_first[s + 1]; ++h) {
        const auto& hit = sky.hits[h];
        const auto w = sky.grid.weights(hit.face, hit.b1, hit.b2);
        for (std::size_t c = 0; c < k; ++c)
          total[c] += w.weight[0] * outgoing[w.sample[0] * k + c] + w.weight[1] * outgoing[w.sample[1] * k + c] +
                      w.weight[2] * outgoing[w.sample[2] * k + c];
      }
      if (sky.rays[s])
        for (std::size_t c = 0; c < k; ++c) out[s * k + c] = float(total[c] / sky.rays[s]);
    }
  });
  return out;
}

}  // namespace

BounceField compute_bounce(const raycast::Scene& scene, const SkyField& sky, const std::vector<float>& albedo,
                           int channels, const Eigen::Vector3d& toward_sun, int bounces,
                           const shadow::SunDisc& sun_disc, double relative_offset) {
  if (bounces < 1 || bounces > 64) throw Error("interreflection: bounces must be in [1, 64]");
  const auto k = std::size_t(channels);
  if (albedo.size() != sky.grid.size() * k) throw Error("interreflection: the albedo is not one value per sample and channel");
  const auto start = std::chrono::steady_clock::now();
  const auto& mesh = scene.mesh();
  const auto normals = mesh.face_normals();
  const double offset = shadow::shadow_ray_offset(mesh, relative_offset);
  BounceField field;
  field.channels = channels;
  field.bounces = bounces;
  const std::size_t n = sky.grid.size();
  field.sunlit.assign(n, 0);
  std::vector<float> sun_direct(n, 0.0f);
  std::atomic<std::size_t> rays{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sky.grid.faces(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
    std::size_t cast = 0;
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const double cosine = normals[f].dot(toward_sun);
      if (!(cosine > 0)) continue;
      const int res = sky.grid.resolution[f];
      for (int j = 0; j <= res; ++j)
        for (int i = 0; i + j <= res; ++i) {
          const std::size_t s = sky.grid.index(f, i, j);
          const Eigen::Vector3d p = sky.grid.position_inside(mesh, f, i, j, 4 * offset);
          ++cast;
          const bool centre_blocked = shadow::blocked_toward_sun(scene, p, normals[f], toward_sun, offset);
          const double share = shadow::visible_share(scene, p, normals[f], toward_sun, offset, sun_disc, centre_blocked, cast);
          if (!(share > 0)) continue;
          field.sunlit[s] = 1;
          sun_direct[s] = float(share * cosine);
        }
    }
    rays += cast;
  });
  field.shadow_rays = rays;
  // Per part, order by order: the light bounced once is gathered from ρ·direct, each next one from ρ·(the last).
  auto solve = [&](const std::vector<float>& direct, std::vector<std::vector<float>>& orders) {
    std::vector<float> outgoing(n * k);
    for (std::size_t s = 0; s < n; ++s)
      for (std::size_t c = 0; c < k; ++c) outgoing[s * k + c] = albedo[s * k + c] * direct[s];
    for (int b = 0; b < bounces; ++b) {
      orders.push_back(gather(sky, outgoing, channels));
      for (std::size_t i = 0; i < n * k; ++i) outgoing[i] = albedo[i] * orders.back()[i];
    }
  };
  solve(sky.visibility, field.sky_orders);
  solve(sun_direct, field.sun_orders);
  field.scale_reflectance(std::vector<double>(k, 1.0));
  field.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return field;
}

void BounceField::scale_reflectance(const std::vector<double>& factor) {
  const auto k = std::size_t(channels);
  if (factor.size() != k) throw Error("interreflection: one reflectance factor per channel expected");
  const std::size_t values = sky_orders.empty() ? 0 : sky_orders.front().size();
  from_sky.assign(values, 0.0f);
  from_sun.assign(values, 0.0f);
  for (std::size_t order = 0; order < sky_orders.size(); ++order) {
    std::vector<float> power(k);
    for (std::size_t c = 0; c < k; ++c) power[c] = float(std::pow(factor[c], double(order + 1)));
    for (std::size_t i = 0; i < values; ++i) {
      sky_orders[order][i] *= power[i % k];
      sun_orders[order][i] *= power[i % k];
      from_sky[i] += sky_orders[order][i];
      from_sun[i] += sun_orders[order][i];
    }
  }
}

}  // namespace umbra::light
