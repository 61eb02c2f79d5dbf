#include "raycast/item_buffer.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/memory_budget.hpp"

namespace umbra::raycast {

namespace {

struct Sample {
  std::uint32_t id = 0;
  float depth = std::numeric_limits<float>::quiet_NaN();
};

// The pixel's id is the one most of its k×k samples see; ties go to the id with a sample nearest the pixel centre
// (a tie to the smallest id would favour the background on every silhouette), then to the smallest id. Its depth
// is the mean over that id's samples. One pass tallies the distinct ids (a handful on any pixel): linear in k²,
// where comparing every sample with every other took 32 s for a 640 x 480 view at k = 16.
Sample majority(const Sample* own, int k) {
  struct Tally {
    std::uint32_t id;
    int count, nearest;
    double depth_sum;
  };
  std::array<Tally, 256> tallies;
  int distinct = 0;
  for (int sy = 0; sy < k; ++sy)
    for (int sx = 0; sx < k; ++sx) {
      const Sample& s = own[sy * k + sx];
      const int off = (2 * sx + 1 - k) * (2 * sx + 1 - k) + (2 * sy + 1 - k) * (2 * sy + 1 - k);  // (1/2k)^2 units
      int t = 0;
      while (t < distinct && tallies[std::size_t(t)].id != s.id) ++t;
      if (t == distinct) tallies[std::size_t(distinct++)] = {s.id, 0, std::numeric_limits<int>::max(), 0.0};
      Tally& tally = tallies[std::size_t(t)];
      ++tally.count;
      tally.nearest = std::min(tally.nearest, off);
      if (s.id != 0) tally.depth_sum += s.depth;
    }
  const Tally* best = &tallies[0];
  for (int t = 1; t < distinct; ++t) {
    const Tally& c = tallies[std::size_t(t)];
    if (c.count > best->count || (c.count == best->count && c.nearest < best->nearest) ||
        (c.count == best->count && c.nearest == best->nearest && c.id < best->id))
      best = &c;
  }
  return {best->id, best->id != 0 ? float(best->depth_sum / best->count) : std::numeric_limits<float>::quiet_NaN()};
}

// The samples at up to 16 pixel positions (the lanes marked in `used`): their rays cast as one packet (or one
// at a time without packets), each sample's face + 1 and depth into `out`. Returns the used lanes without a ray.
std::size_t cast_lanes(const Scene& scene, const sensor::Sensor& sensor, const std::array<Eigen::Vector2d, 16>& pixels,
                       const std::array<bool, 16>& used, DepthKind depth, bool packets, std::array<Sample, 16>& out) {
  std::array<sensor::WorldRay, 16> rays;
  std::array<Eigen::Vector3d, 16> origins, dirs;
  std::array<bool, 16> valid{};
  std::array<std::uint32_t, 16> faces;
  std::array<float, 16> distances;
  std::size_t without_ray = 0;
  std::array<std::optional<sensor::WorldRay>, 16> cast;
  sensor.rays(pixels.data(), used.data(), 16, cast.data());
  for (std::size_t l = 0; l < 16; ++l) {
    const auto& ray = cast[l];
    without_ray += used[l] && !ray;
    valid[l] = bool(ray);
    if (ray) rays[l] = *ray;
    origins[l] = ray ? ray->origin : Eigen::Vector3d::Zero();
    dirs[l] = ray ? ray->direction : Eigen::Vector3d::UnitZ();
  }
  if (packets) {
    scene.intersect16(origins, dirs, valid, faces, distances);
  } else {
    for (std::size_t l = 0; l < 16; ++l) {
      const auto hit = valid[l] ? scene.intersect(origins[l], dirs[l]) : std::nullopt;
      faces[l] = hit ? hit->face : Scene::kNoFace;
      distances[l] = hit ? float(hit->distance) : 0.f;
    }
  }
  for (std::size_t l = 0; l < 16; ++l) {
    out[l] = Sample{};
    if (faces[l] == Scene::kNoFace) continue;
    const double distance = distances[l];
    out[l] = Sample{faces[l] + 1, float(depth == DepthKind::Range ? distance : *sensor.axial_depth(rays[l], distance))};
  }
  return without_ray;
}

// One ray a pixel, cast as 4 x 4 tiles of pixels (a packet's rays stay close together, so its traversal of the
// BVH does too): the item buffer without supersampling. Returns the pixels without a ray.
std::size_t cast_pixel_tiles(const Scene& scene, const sensor::Sensor& sensor, DepthKind depth, bool packets,
                             const Image<std::uint8_t>* only, ItemBuffer& out) {
  const int width = sensor.width(), height = sensor.height();
  std::atomic<std::size_t> without_ray{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, (height + 3) / 4), [&](const tbb::blocked_range<int>& tile_rows) {
    std::size_t local_without_ray = 0;
    std::array<Eigen::Vector2d, 16> pixels;
    std::array<bool, 16> used{};
    std::array<Sample, 16> samples;
    for (int ty = tile_rows.begin(); ty != tile_rows.end(); ++ty)
      for (int x0 = 0; x0 < width; x0 += 4) {
        bool any = false;
        for (int l = 0; l < 16; ++l) {
          const int x = x0 + (l & 3), y = 4 * ty + (l >> 2);
          used[std::size_t(l)] = x < width && y < height && (!only || only->at(x, y));
          any = any || used[std::size_t(l)];
          pixels[std::size_t(l)] = {x + 0.5, y + 0.5};
        }
        if (!any) continue;
        local_without_ray += cast_lanes(scene, sensor, pixels, used, depth, packets, samples);
        for (int l = 0; l < 16; ++l) {
          if (!samples[std::size_t(l)].id) continue;
          const int x = x0 + (l & 3), y = 4 * ty + (l >> 2);
          out.ids.at(x, y) = samples[std::size_t(l)].id;
          out.depth.at(x, y) = samples[std::size_t(l)].depth;
        }
      }
    without_ray += local_without_ray;
  });
  return without_ray;
}

// k×k rays a pixel (k > 1), a pixel row's samples at a time in packets of 16 consecutive samples, each pixel
// the majority of its samples. Returns the samples without a ray.
std::size_t cast_supersampled_rows(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options,
                                   int k, ItemBuffer& out) {
  const int width = sensor.width(), height = sensor.height();
  std::atomic<std::size_t> without_ray{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    const std::size_t samples_per_row = std::size_t(width) * k, count = samples_per_row * k;
    std::vector<Sample> samples(count);
    std::size_t local_without_ray = 0;
    std::array<Eigen::Vector2d, 16> pixels;
    std::array<bool, 16> used{};
    std::array<Sample, 16> lanes;
    std::array<Sample, 256> own;  // one pixel's k×k samples
    for (int y = rows.begin(); y != rows.end(); ++y) {
      // The row's k sample rows, 16 consecutive samples a packet.
      for (std::size_t base = 0; base < count; base += 16) {
        for (std::size_t l = 0; l < 16; ++l) {
          const std::size_t i = base + l, sx = i % samples_per_row, sy = i / samples_per_row;
          used[l] = i < count;
          pixels[l] = {(double(sx) + 0.5) / k, y + (double(sy) + 0.5) / k};
        }
        local_without_ray += cast_lanes(scene, sensor, pixels, used, options.depth, options.packets, lanes);
        for (std::size_t l = 0; l < 16 && base + l < count; ++l) samples[base + l] = lanes[l];
      }
      for (int x = 0; x < width; ++x) {
        for (int sy = 0; sy < k; ++sy)
          for (int sx = 0; sx < k; ++sx)
            own[std::size_t(sy) * k + sx] = samples[std::size_t(sy) * samples_per_row + std::size_t(x) * k + sx];
        const Sample pixel = majority(own.data(), k);
        out.ids.at(x, y) = pixel.id;
        out.depth.at(x, y) = pixel.depth;
      }
    }
    without_ray += local_without_ray;
  });
  return without_ray;
}

// Adaptive supersampling's second pass: k×k rays on the pixels whose 4 neighbours do not all show their face.
// Returns how many pixels it refined.
std::size_t refine_edges(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options,
                         int k_most, ItemBuffer& out) {
  const int width = sensor.width(), height = sensor.height();
  std::vector<std::pair<int, int>> edges;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint32_t id = out.ids.at(x, y);
      if ((x > 0 && out.ids.at(x - 1, y) != id) || (x + 1 < width && out.ids.at(x + 1, y) != id) ||
          (y > 0 && out.ids.at(x, y - 1) != id) || (y + 1 < height && out.ids.at(x, y + 1) != id))
        edges.emplace_back(x, y);
    }
  const int n = k_most * k_most;
  tbb::parallel_for(std::size_t(0), edges.size(), [&](std::size_t e) {
    const auto [x, y] = edges[e];
    std::array<Sample, 256> own;
    std::array<Eigen::Vector2d, 16> pixels;
    std::array<bool, 16> used{};
    std::array<Sample, 16> lanes;
    for (int base = 0; base < n; base += 16) {
      for (int l = 0; l < 16; ++l) {
        const int i = base + l;
        used[std::size_t(l)] = i < n;
        pixels[std::size_t(l)] = {x + (i % k_most + 0.5) / k_most, y + (i / k_most + 0.5) / k_most};
      }
      cast_lanes(scene, sensor, pixels, used, options.depth, true, lanes);
      for (int l = 0; l < 16 && base + l < n; ++l) own[std::size_t(base + l)] = lanes[std::size_t(l)];
    }
    const Sample pixel = majority(own.data(), k_most);
    out.ids.at(x, y) = pixel.id;
    out.depth.at(x, y) = pixel.depth;
  });
  return edges.size();
}

}  // namespace

ItemBuffer render_item_buffer(const Scene& scene, const camera::Camera& camera, const Rigid3& cam_from_world,
                              const ItemBufferOptions& options) {
  return render_item_buffer(scene, sensor::CentralSensor(camera, cam_from_world), options);
}

ItemBuffer render_item_buffer(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options) {
  const int k_most = options.supersampling;
  // Adaptive: one ray a pixel first, k×k only where a neighbour shows another face (edges and silhouettes).
  const int k = options.adaptive ? 1 : k_most;
  if (k_most < 1 || k_most > 16) throw Error("item buffer: supersampling must be 1..16, got " + std::to_string(k_most));
  const auto start = std::chrono::steady_clock::now();
  const int width = sensor.width(), height = sensor.height();
  if (options.depth == DepthKind::Z && !sensor.axial_depth({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}, 1))
    throw Error("item buffer: z depth needs a central camera; use range depth for this sensor");
  check_memory(double(width) * height * 8, "a " + std::to_string(width) + " x " + std::to_string(height) + " item buffer");
  ItemBuffer out;
  out.ids = Image<std::uint32_t>(width, height, 1, 0);
  out.depth = Image<float>(width, height, 1, std::numeric_limits<float>::quiet_NaN());
  const Image<std::uint8_t>* only = options.cast_only;
  if (only && (k_most != 1 || only->width != width || only->height != height))
    throw Error("item buffer: a mask of pixels to cast needs one ray a pixel and the sensor's size");
  std::size_t without_ray = 0;
  if (k == 1) without_ray = cast_pixel_tiles(scene, sensor, options.depth, options.packets, only, out);
  else without_ray = cast_supersampled_rows(scene, sensor, options, k, out);
  out.rays = std::size_t(width) * height * k * k;
  if (only) out.rays = std::size_t(std::count_if(only->pixels.begin(), only->pixels.end(), [](std::uint8_t m) { return m != 0; }));
  out.pixels_without_ray = without_ray / std::size_t(k * k);
  if (options.adaptive && k_most > 1) {
    out.pixels_refined = refine_edges(scene, sensor, options, k_most, out);
    out.rays += out.pixels_refined * std::size_t(k_most * k_most);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace umbra::raycast
