#include "raycast/item_buffer_cache.hpp"

#include <sys/stat.h>
#include <xxhash.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <system_error>

#include "core/atomic_file.hpp"
#include "core/binary_file.hpp"
#include "core/cache_entry.hpp"
#include "core/error.hpp"
#include "core/pixel_allocator.hpp"

namespace umbra::raycast {

namespace {

// Raised whenever the layout below or what goes into the key changes: older entries then miss, never mislead.
constexpr std::uint32_t kFormatVersion = 1;
constexpr char kMagic[8] = {'U', 'M', 'B', 'R', 'A', 'I', 'B', '\n'};
constexpr int kKeyGrid = 17;  // the sensor's rays through 17 x 17 pixels go into the key

// The entry's header, then width x height face ids (uint32), the depths (float), and an XXH3-64 of those two.
// Native byte order: the version and the magic word refuse an entry from another kind of machine.
struct Header {
  char magic[8];
  std::uint32_t version, width, height, depth_kind;
  std::uint64_t key_high, key_low;
  std::uint64_t rays, pixels_without_ray, pixels_refined;
};
static_assert(sizeof(Header) == 64, "the header's layout is part of the file format");

struct HashState {
  XXH3_state_t* state = XXH3_createState();
  HashState() {
    if (!state || XXH3_128bits_reset(state) == XXH_ERROR) throw Error("item buffer cache: cannot start a hash");
  }
  ~HashState() { XXH3_freeState(state); }
  HashState(const HashState&) = delete;
  HashState& operator=(const HashState&) = delete;
  void add(const void* data, std::size_t bytes) { XXH3_128bits_update(state, data, bytes); }
  template <class T>
  void add_value(const T& value) {
    add(&value, sizeof value);
  }
};

std::uint64_t payload_checksum(const ItemBuffer& b) {
  return Checksum64().add(b.ids.pixels.data(), b.ids.pixels.size()).add(b.depth.pixels.data(), b.depth.pixels.size()).digest();
}

// A width x height raster of T at `offset` in the file: its pages mapped where the system allows (see
// pixel_memory::map_next_allocation), read otherwise.
template <class T>
bool read_raster(std::FILE* f, std::size_t offset, int width, int height, Image<T>& out) {
  const std::size_t bytes = std::size_t(width) * height * sizeof(T);
  const bool mapped = pixel_memory::map_next_allocation(fileno(f), offset, bytes);
  out = Image<T>::unfilled(width, height, 1);
  if (mapped && pixel_memory::take_back_pending_mapping()) return true;
  return std::fseek(f, long(offset), SEEK_SET) == 0 && read_exactly(f, out.pixels.data(), bytes);
}

// The entry at `path` when it holds `key` for a width x height buffer; otherwise none, and `why` says why.
std::optional<ItemBuffer> read_entry(const std::string& path, const ItemBufferKey& key, int width, int height,
                                     DepthKind kind, std::string& why) {
  Header h{};
  BinaryFile f = open_entry(path, kMagic, kFormatVersion, h, "an item buffer", why);
  if (!f) return std::nullopt;
  if (h.key_high != key.high || h.key_low != key.low || int(h.width) != width || int(h.height) != height ||
      h.depth_kind != std::uint32_t(kind)) {
    why = "its header is another buffer's (key, size or depth kind)";
    return std::nullopt;
  }
  const std::size_t pixels = std::size_t(width) * height;
  const std::size_t ids_at = sizeof(Header), depth_at = ids_at + pixels * sizeof(std::uint32_t);
  const std::size_t sum_at = depth_at + pixels * sizeof(float);
  struct stat file {};
  ItemBuffer b;
  std::uint64_t stored_sum = 0;
  if (fstat(fileno(f.get()), &file) != 0 || std::size_t(file.st_size) != sum_at + sizeof stored_sum ||
      !read_raster(f.get(), ids_at, width, height, b.ids) || !read_raster(f.get(), depth_at, width, height, b.depth) ||
      std::fseek(f.get(), long(sum_at), SEEK_SET) != 0 || !read_exactly(f.get(), &stored_sum, sizeof stored_sum)) {
    why = "truncated or too long";
    return std::nullopt;
  }
  if (payload_checksum(b) != stored_sum) {
    why = "its pixels do not match their checksum";
    return std::nullopt;
  }
  b.rays = h.rays;
  b.pixels_without_ray = h.pixels_without_ray;
  b.pixels_refined = h.pixels_refined;
  return b;
}

// Written under a temporary name and renamed: a reader sees a whole entry or none. One writer at a time in
// this process (two views with the same sensor would share the temporary's name).
void write_entry(const std::string& path, const ItemBufferKey& key, const ItemBuffer& b, DepthKind kind) {
  static std::mutex writing;
  const std::lock_guard<std::mutex> lock(writing);
  write_entry_atomically(path, [&](std::FILE* f) {
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = kFormatVersion;
    h.width = std::uint32_t(b.ids.width), h.height = std::uint32_t(b.ids.height);
    h.depth_kind = std::uint32_t(kind);
    h.key_high = key.high, h.key_low = key.low;
    h.rays = b.rays, h.pixels_without_ray = b.pixels_without_ray, h.pixels_refined = b.pixels_refined;
    const std::uint64_t sum = payload_checksum(b);
    write_exactly(f, &h, sizeof h, path);
    write_exactly(f, b.ids.pixels.data(), b.ids.pixels.size() * sizeof(std::uint32_t), path);
    write_exactly(f, b.depth.pixels.data(), b.depth.pixels.size() * sizeof(float), path);
    write_exactly(f, &sum, sizeof sum, path);
  });
}

}  // namespace

std::string ItemBufferKey::hex() const {
  char text[33];
  std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(high),
                static_cast<unsigned long long>(low));
  return text;
}

ItemBufferKey item_buffer_key(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options) {
  HashState hash;
  hash.add_value(kFormatVersion);
  const auto& mesh = scene.mesh();
  hash.add_value(mesh.vertices.size());
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "vertices are hashed as one array");
  hash.add(mesh.vertices.data(), mesh.vertices.size() * sizeof(Eigen::Vector3d));
  hash.add_value(mesh.faces.size());
  hash.add(mesh.faces.data(), mesh.faces.size() * sizeof(mesh.faces[0]));
  const std::array<std::int32_t, 5> sampling = {sensor.width(), sensor.height(), options.supersampling,
                                                options.adaptive ? 1 : 0, std::int32_t(options.depth)};
  hash.add(sampling.data(), sizeof sampling);
  for (int j = 0; j < kKeyGrid; ++j)
    for (int i = 0; i < kKeyGrid; ++i) {
      const Eigen::Vector2d pixel(0.5 + (sensor.width() - 1) * double(i) / (kKeyGrid - 1),
                                  0.5 + (sensor.height() - 1) * double(j) / (kKeyGrid - 1));
      const auto ray = sensor.ray(pixel);
      const std::uint8_t has_ray = ray ? 1 : 0;
      hash.add_value(has_ray);
      if (!ray) continue;
      hash.add(ray->origin.data(), 3 * sizeof(double));
      hash.add(ray->direction.data(), 3 * sizeof(double));
    }
  const XXH128_hash_t digest = XXH3_128bits_digest(hash.state);
  return {digest.high64, digest.low64};
}

void check_item_buffer(const Scene& scene, const sensor::Sensor& sensor, const ItemBuffer& b, DepthKind kind,
                       const std::string& where) {
  if (b.ids.width != sensor.width() || b.ids.height != sensor.height() || b.depth.width != b.ids.width ||
      b.depth.height != b.ids.height)
    fail(where, "", "item buffer of " + std::to_string(b.ids.width) + "x" + std::to_string(b.ids.height) +
                        " pixels, the view has " + std::to_string(sensor.width()) + "x" +
                        std::to_string(sensor.height()));
  std::size_t checked = 0, wrong = 0;
  for (int k = 0; k < 2000; ++k) {
    // A low-discrepancy walk over the image (golden-ratio steps).
    const int x = int(std::fmod(0.5 + k * 0.6180339887, 1.0) * sensor.width());
    const int y = int((k + 0.5) / 2000 * sensor.height());
    const std::uint32_t id = b.ids.at(x, y);
    if (id == 0) continue;
    if (id > scene.mesh().num_faces()) fail(where, "", "face id " + std::to_string(id) + " beyond the mesh");
    const auto ray = sensor.ray({x + 0.5, y + 0.5});
    const auto hit = ray ? scene.intersect(ray->origin, ray->direction) : std::nullopt;
    ++checked;
    if (!hit || hit->face + 1 != id) {
      ++wrong;
      continue;
    }
    const auto depth = kind == DepthKind::Range ? std::optional<double>(hit->distance)
                                                : sensor.axial_depth(*ray, hit->distance);
    if (!depth || std::abs(*depth - b.depth.at(x, y)) > 1e-4 * std::abs(*depth)) ++wrong;
  }
  if (checked > 0 && wrong > checked / 10)
    fail(where, "", std::to_string(wrong) + " of " + std::to_string(checked) +
                        " checked pixels disagree with this mesh and view (another mesh, pose, or depth kind?)");
}

CachedItemBuffer cached_item_buffer(const Scene& scene, const sensor::Sensor& sensor, const ItemBufferOptions& options,
                                    const std::string& dir) {
  if (options.cast_only) throw Error("item buffer cache: a buffer cast only in part is not cached");
  CachedItemBuffer out;
  const ItemBufferKey key = item_buffer_key(scene, sensor, options);
  out.path = (std::filesystem::path(dir) / (key.hex() + ".ibuf")).string();
  out.buffer = fetch_or_make<ItemBuffer>(
      out, "cast again",
      [&](std::string& why) -> std::optional<ItemBuffer> {
        auto b = read_entry(out.path, key, sensor.width(), sensor.height(), options.depth, why);
        if (!b) return std::nullopt;
        try {
          check_item_buffer(scene, sensor, *b, options.depth, out.path);
        } catch (const Error& e) {
          why = e.what();
          return std::nullopt;
        }
        return b;
      },
      [&] { return render_item_buffer(scene, sensor, options); },
      [&](const ItemBuffer& b) { write_entry(out.path, key, b, options.depth); });
  return out;
}

}  // namespace umbra::raycast
