#include "light/sky_field_cache.hpp"

#include <xxhash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/binary_file.hpp"
#include "core/cache_entry.hpp"
#include "core/error.hpp"

namespace umbra::light {

namespace {

// Raised whenever the layout below, what goes into the key, or how a field is cast changes.
constexpr std::uint32_t kFormatVersion = 1;
constexpr char kMagic[8] = {'U', 'M', 'B', 'R', 'A', 'S', 'K', 'Y'};
constexpr int kFacesChecked = 16;

// The header, then per sample V (float), rays (uint32) and its first hit (uint64, one more at the end), the hits,
// and an XXH3-64 of all of those. Native byte order: the magic word and version refuse another machine's entry.
struct Header {
  char magic[8];
  std::uint32_t version, reserved;
  std::uint64_t key_high, key_low;
  std::uint64_t samples, hits, rays_cast;
};
static_assert(sizeof(Header) == 56, "the header's layout is part of the file format");
static_assert(sizeof(GatherHit) == 12, "hits are stored as they lie in memory");

struct Key {
  std::uint64_t high = 0, low = 0;
};

Key key_of(const raycast::Scene& scene, const SkyOptions& o) {
  XXH3_state_t* state = XXH3_createState();
  if (!state || XXH3_128bits_reset(state) == XXH_ERROR) throw Error("sky field cache: cannot start a hash");
  auto add = [&](const void* data, std::size_t bytes) { XXH3_128bits_update(state, data, bytes); };
  add(&kFormatVersion, sizeof kFormatVersion);
  const auto& mesh = scene.mesh();
  const std::uint64_t sizes[2] = {mesh.vertices.size(), mesh.faces.size()};
  add(sizes, sizeof sizes);
  add(mesh.vertices.data(), mesh.vertices.size() * sizeof(Eigen::Vector3d));
  add(mesh.faces.data(), mesh.faces.size() * sizeof(mesh.faces[0]));
  const double reals[2] = {o.spacing, o.relative_offset};
  const std::int64_t integers[3] = {std::int64_t(o.target_samples), o.rays, o.first_rays};
  add(reals, sizeof reals);
  add(integers, sizeof integers);
  const XXH128_hash_t digest = XXH3_128bits_digest(state);
  XXH3_freeState(state);
  return {digest.high64, digest.low64};
}

std::uint64_t checksum(const SkyField& f) {
  return Checksum64()
      .add(f.visibility.data(), f.visibility.size())
      .add(f.rays.data(), f.rays.size())
      .add(f.hits_first.data(), f.hits_first.size())
      .add(f.hits.data(), f.hits.size())
      .digest();
}

template <class T>
bool read_vector(std::FILE* f, std::vector<T>& v, std::size_t count) {
  v.resize(count);
  return read_exactly(f, v.data(), count * sizeof(T));
}

// The entry's field on `grid` (rebuilt from the mesh and options) when it holds `key`; otherwise none, and why.
std::optional<SkyField> read_entry(const std::string& path, const Key& key, const SurfaceGrid& grid,
                                   const SkyOptions& options, std::size_t faces, std::string& why) {
  Header h{};
  BinaryFile f = open_entry(path, kMagic, kFormatVersion, h, "a sky field", why);
  if (!f) return std::nullopt;
  if (h.key_high != key.high || h.key_low != key.low || h.samples != grid.size()) {
    why = "its header is another field's (key or samples)";
    return std::nullopt;
  }
  if (h.hits > std::uint64_t(1) << 34) {
    why = "it claims more hits than a field can have";
    return std::nullopt;
  }
  SkyField field;
  field.grid = grid;
  field.options = options;
  field.rays_cast = h.rays_cast;
  std::uint64_t stored_sum = 0;
  if (!read_vector(f.get(), field.visibility, h.samples) || !read_vector(f.get(), field.rays, h.samples) ||
      !read_vector(f.get(), field.hits_first, h.samples + 1) || !read_vector(f.get(), field.hits, h.hits) ||
      !read_exactly(f.get(), &stored_sum, sizeof stored_sum) || std::fgetc(f.get()) != EOF) {
    why = "truncated or too long";
    return std::nullopt;
  }
  if (checksum(field) != stored_sum) {
    why = "its contents do not match their checksum";
    return std::nullopt;
  }
  if (field.hits_first.front() != 0 || field.hits_first.back() != h.hits) {
    why = "its hit index is inconsistent";
    return std::nullopt;
  }
  for (std::size_t s = 0; s < h.samples; ++s)
    if (field.hits_first[s] > field.hits_first[s + 1]) {
      why = "its hit index is inconsistent";
      return std::nullopt;
    }
  for (const auto& hit : field.hits)
    if (hit.face >= faces) {
      why = "a hit names a face beyond the mesh";
      return std::nullopt;
    }
  return field;
}

void write_entry(const std::string& path, const Key& key, const SkyField& field) {
  write_entry_atomically(path, [&](std::FILE* f) {
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = kFormatVersion;
    h.key_high = key.high, h.key_low = key.low;
    h.samples = field.grid.size(), h.hits = field.hits.size(), h.rays_cast = field.rays_cast;
    const std::uint64_t sum = checksum(field);
    write_exactly(f, &h, sizeof h, path);
    write_exactly(f, field.visibility.data(), field.visibility.size() * sizeof(float), path);
    write_exactly(f, field.rays.data(), field.rays.size() * sizeof(std::uint32_t), path);
    write_exactly(f, field.hits_first.data(), field.hits_first.size() * sizeof(std::size_t), path);
    write_exactly(f, field.hits.data(), field.hits.size() * sizeof(GatherHit), path);
    write_exactly(f, &sum, sizeof sum, path);
  });
}

}  // namespace

CachedSkyField cached_sky_field(const raycast::Scene& scene, const SkyOptions& options, const std::string& dir) {
  CachedSkyField out;
  const Key key = key_of(scene, options);
  char name[40];
  std::snprintf(name, sizeof name, "%016llx%016llx.usky", static_cast<unsigned long long>(key.high),
                static_cast<unsigned long long>(key.low));
  out.path = (std::filesystem::path(dir) / name).string();
  out.field = fetch_or_make<SkyField>(
      out, "cast again",
      [&](std::string& why) -> std::optional<SkyField> {
        const auto grid = make_surface_grid(scene.mesh(), options.spacing, options.target_samples);
        auto field = read_entry(out.path, key, grid, options, scene.mesh().faces.size(), why);
        if (!field) return std::nullopt;
        // Faces spread over the mesh (golden-ratio steps), cast again.
        for (int k = 0; k < kFacesChecked && grid.faces() > 0; ++k)
          if (!face_agrees(scene, *field, std::size_t(std::fmod(0.5 + k * 0.6180339887, 1.0) * grid.faces()))) {
            why = "faces cast again disagree with it";
            return std::nullopt;
          }
        return field;
      },
      [&] { return compute_sky_field(scene, options); },
      [&](const SkyField& field) { write_entry(out.path, key, field); });
  return out;
}

}  // namespace umbra::light
