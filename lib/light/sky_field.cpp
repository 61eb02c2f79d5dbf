#include "light/sky_field.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::light {

namespace {

double hash_unit(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return double(h >> 11) * 0x1.0p-53;
}

struct SampleRays {
  int cast = 0, escaped = 0;
  std::vector<GatherHit> hits;
};

// Rays [from, to) for one sample, 16 at a time, stratified among themselves (each pass of the adaptive scheme
// covers the whole hemisphere, so that a first pass of 16 is not 16 rays near the normal).
void cast_rays(const raycast::Scene& scene, std::uint32_t face, const Eigen::Vector3d& origin, const Eigen::Vector3d& normal,
               int from, int to, std::uint64_t seed, double offset, SampleRays& out) {
  const auto& mesh = scene.mesh();
  for (int start = from; start < to; start += 16) {
    std::array<Eigen::Vector3d, 16> origins, directions;
    std::array<bool, 16> valid{};
    for (int l = 0; l < 16; ++l) {
      valid[l] = start + l < to;
      origins[l] = origin;
      directions[l] = valid[l] ? cosine_direction(normal, start + l - from, to - from, seed * 65537 + std::uint64_t(from)) : normal;
    }
    std::array<std::optional<raycast::Hit>, 16> found;
    scene.intersect16(origins, directions, valid, found);
    for (int l = 0; l < 16; ++l) {
      if (!valid[l]) continue;
      ++out.cast;
      // A hit of the sample's own face within the offset is float noise of the surface itself, not a blocker.
      if (!found[l] || (found[l]->face == face && found[l]->distance < 2 * offset)) {
        ++out.escaped;
        continue;
      }
      const Eigen::Vector3d q = origin + found[l]->distance * directions[l];
      const Eigen::Vector2d b = barycentric(mesh, found[l]->face, q);
      out.hits.push_back({found[l]->face, float(b.x()), float(b.y())});
    }
  }
}

}  // namespace

Eigen::Vector3d cosine_direction(const Eigen::Vector3d& normal, int i, int count, std::uint64_t seed) {
  const int side = std::max(1, int(std::lround(std::sqrt(double(count)))));
  const int cells = side * side;
  // Ray i takes stratum i mod cells (rays beyond a full square start a second pass over the strata).
  const int stratum = i % cells;
  const double u1 = (stratum / side + hash_unit(seed, std::uint64_t(2 * i))) / side;
  const double u2 = (stratum % side + hash_unit(seed, std::uint64_t(2 * i + 1))) / side;
  const double r = std::sqrt(u1), phi = 2 * M_PI * (u2 + hash_unit(seed, ~0ull));
  const Eigen::Vector3d helper = std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t = normal.cross(helper).normalized(), s = normal.cross(t);
  return (r * std::cos(phi) * t + r * std::sin(phi) * s + std::sqrt(std::max(0.0, 1 - u1)) * normal).normalized();
}

namespace {

// One face's samples (in the grid's order): what their rays found. A face depends on itself alone, so that a
// stored field can be checked face by face.
std::vector<SampleRays> face_rays(const raycast::Scene& scene, const SurfaceGrid& grid, const Eigen::Vector3d& normal,
                                  std::size_t f, const SkyOptions& options, double offset) {
  const auto& mesh = scene.mesh();
  const int first = std::clamp(options.first_rays, 1, options.rays);
  const int res = grid.resolution[f];
  // First pass everywhere; the full count where the first rays disagree among themselves or with a
  // neighbour's (the sky is partly hidden there, or next to it).
  const std::size_t base = grid.first[f], count = grid.first[f + 1] - base;
  std::vector<SampleRays> rays(count);
  std::vector<Eigen::Vector3d> origins(count);
  for (int j = 0; j <= res; ++j)
    for (int i = 0; i + j <= res; ++i) {
      const std::size_t k = grid.index(f, i, j) - base;
      origins[k] = grid.position_inside(mesh, f, i, j, 4 * offset) + offset * normal;
      cast_rays(scene, std::uint32_t(f), origins[k], normal, 0, first, base + k, offset, rays[k]);
    }
  std::vector<int> first_pass(count);  // 1: all rays left, 0: all hit, -1: some of each
  for (std::size_t k = 0; k < count; ++k)
    first_pass[k] = rays[k].escaped == rays[k].cast ? 1 : rays[k].escaped == 0 ? 0 : -1;
  auto open = [&](int i, int j) { return first_pass[grid.index(f, i, j) - base]; };
  for (int j = 0; j <= res; ++j)
    for (int i = 0; i + j <= res; ++i) {
      const int own = open(i, j);
      bool refine = own < 0;
      for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, -1}, {-1, 1}}) {
        const int ii = i + di, jj = j + dj;
        if (!refine && ii >= 0 && jj >= 0 && ii + jj <= res) refine = open(ii, jj) != own;
      }
      const std::size_t k = grid.index(f, i, j) - base;
      if (refine) cast_rays(scene, std::uint32_t(f), origins[k], normal, first, options.rays, base + k, offset, rays[k]);
    }
  return rays;
}

}  // namespace

SkyField compute_sky_field(const raycast::Scene& scene, const SkyOptions& options) {
  if (options.rays < 1 || options.rays > 65536) throw Error("sky field: rays per sample must be in [1, 65536]");
  const auto start = std::chrono::steady_clock::now();
  const auto& mesh = scene.mesh();
  SkyField field;
  field.options = options;
  field.grid = make_surface_grid(mesh, options.spacing, options.target_samples);
  const std::size_t n = field.grid.size();
  field.visibility.assign(n, 1.0f);
  field.rays.assign(n, 0);
  const double offset = shadow::shadow_ray_offset(mesh, options.relative_offset);
  const auto normals = mesh.face_normals();
  std::vector<std::vector<GatherHit>> per_sample(n);
  Progress progress("sky visibility", mesh.faces.size(), "faces");
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.faces.size(), 64), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      auto rays = face_rays(scene, field.grid, normals[f], f, options, offset);
      const std::size_t base = field.grid.first[f];
      for (std::size_t k = 0; k < rays.size(); ++k) {
        field.visibility[base + k] = float(rays[k].escaped) / float(rays[k].cast);
        field.rays[base + k] = std::uint32_t(rays[k].cast);
        per_sample[base + k] = std::move(rays[k].hits);
      }
    }
    progress.advance(range.size());
  });
  field.hits_first.resize(n + 1);
  std::size_t total = 0;
  for (std::size_t s = 0; s < n; ++s) {
    field.hits_first[s] = total;
    total += per_sample[s].size();
    field.rays_cast += field.rays[s];
  }
  field.hits_first[n] = total;
  field.hits.reserve(total);
  for (auto& h : per_sample) field.hits.insert(field.hits.end(), h.begin(), h.end());
  field.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return field;
}

bool face_agrees(const raycast::Scene& scene, const SkyField& field, std::size_t face) {
  const auto& mesh = scene.mesh();
  if (face >= field.grid.faces()) return false;
  const double offset = shadow::shadow_ray_offset(mesh, field.options.relative_offset);
  const auto rays = face_rays(scene, field.grid, mesh.face_normal(face), face, field.options, offset);
  const std::size_t base = field.grid.first[face];
  for (std::size_t k = 0; k < rays.size(); ++k) {
    const std::size_t s = base + k;
    if (field.rays[s] != std::uint32_t(rays[k].cast) ||
        field.visibility[s] != float(rays[k].escaped) / float(rays[k].cast) ||
        field.hits_first[s + 1] - field.hits_first[s] != rays[k].hits.size())
      return false;
    for (std::size_t h = 0; h < rays[k].hits.size(); ++h) {
      const auto& a = field.hits[field.hits_first[s] + h];
      const auto& b = rays[k].hits[h];
      if (a.face != b.face || a.b1 != b.b1 || a.b2 != b.b2) return false;
    }
  }
  return true;
}

}  // namespace umbra::light
