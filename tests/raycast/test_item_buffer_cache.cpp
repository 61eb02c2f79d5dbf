#include <xxhash.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>
#include <iterator>

#include "mesh/shapes.hpp"
#include "raycast/item_buffer_cache.hpp"
#include "test_data.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

constexpr std::size_t kHeaderBytes = 64;

std::unique_ptr<sensor::Sensor> camera_at(const Vector3d& eye, double focal = 200) {
  const Vector3d z = (Vector3d(0, 0, 1) - eye).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();
  Eigen::Matrix3d rotation;
  rotation.row(0) = x, rotation.row(1) = z.cross(x), rotation.row(2) = z;
  const Eigen::Quaterniond q(rotation);
  return std::make_unique<sensor::CentralSensor>(camera::Camera(camera::Model::Pinhole, 160, 120, {focal, focal, 80, 60}),
                                                 Rigid3{q, -(q * eye)});
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

bool same_buffer(const raycast::ItemBuffer& a, const raycast::ItemBuffer& b) {
  if (a.ids.pixels != b.ids.pixels || a.depth.pixels.size() != b.depth.pixels.size()) return false;
  return std::memcmp(a.depth.pixels.data(), b.depth.pixels.data(), a.depth.pixels.size() * sizeof(float)) == 0;
}

}  // namespace

TEST_CASE("item buffer cache: cast and stored once, then read back bit for bit", "[raycast]") {
  const auto dir = scratch_dir("item_buffer_cache_roundtrip") / "cache";
  const auto mesh = mesh::box_on_ground(10, 2, 3, 4);
  const raycast::Scene scene(mesh);
  const auto sensor = camera_at({-12, -14, 8});
  const auto first = raycast::cached_item_buffer(scene, *sensor, {}, dir.string());
  CHECK_FALSE(first.from_cache);
  CHECK(first.stored);
  CHECK(first.note.empty());
  CHECK(std::filesystem::file_size(first.path) == kHeaderBytes + 160 * 120 * 8 + 8);
  const auto second = raycast::cached_item_buffer(scene, *sensor, {}, dir.string());
  CHECK(second.from_cache);
  CHECK(second.note.empty());
  CHECK(second.path == first.path);
  CHECK(same_buffer(first.buffer, second.buffer));
  CHECK(same_buffer(second.buffer, raycast::render_item_buffer(scene, *sensor)));
  CHECK(second.buffer.rays == first.buffer.rays);
}

TEST_CASE("item buffer cache: the key changes with the mesh, the sensor and the sampling", "[raycast]") {
  const auto mesh = mesh::box_on_ground(10, 2, 3, 4);
  const raycast::Scene scene(mesh);
  const auto sensor = camera_at({-12, -14, 8});
  const auto key = raycast::item_buffer_key(scene, *sensor, {});
  CHECK(key.hex().size() == 32);
  CHECK(raycast::item_buffer_key(scene, *camera_at({-12, -14, 8}), {}) == key);  // the same sensor made again
  // A vertex moved by a micrometre, a camera moved by a micrometre or with another focal length.
  auto moved = mesh;
  moved.vertices[3].z() += 1e-6;
  const raycast::Scene moved_scene(moved);
  CHECK_FALSE(raycast::item_buffer_key(moved_scene, *sensor, {}) == key);
  CHECK_FALSE(raycast::item_buffer_key(scene, *camera_at({-12, -14, 8 + 1e-6}), {}) == key);
  CHECK_FALSE(raycast::item_buffer_key(scene, *camera_at({-12, -14, 8}, 201), {}) == key);
  raycast::ItemBufferOptions options;
  options.supersampling = 3;
  CHECK_FALSE(raycast::item_buffer_key(scene, *sensor, options) == key);
  options.adaptive = true;
  const auto adaptive = raycast::item_buffer_key(scene, *sensor, options);
  CHECK_FALSE(adaptive == raycast::item_buffer_key(scene, *sensor, {}));
  options = {};
  options.depth = raycast::DepthKind::Z;
  CHECK_FALSE(raycast::item_buffer_key(scene, *sensor, options) == key);
}

TEST_CASE("item buffer cache: a damaged or forged entry is cast again and replaced, never used", "[raycast]") {
  const auto dir = scratch_dir("item_buffer_cache_damaged") / "cache";
  const auto mesh = mesh::box_on_ground(10, 2, 3, 4);
  const raycast::Scene scene(mesh);
  const auto sensor = camera_at({-12, -14, 8});
  const auto truth = raycast::render_item_buffer(scene, *sensor);
  const auto stored = raycast::cached_item_buffer(scene, *sensor, {}, dir.string());
  const std::string good = file_bytes(stored.path);
  auto expect_recast = [&](const std::string& bytes, const std::string& why) {
    write_bytes(stored.path, bytes);
    const auto again = raycast::cached_item_buffer(scene, *sensor, {}, dir.string());
    INFO(again.note);
    CHECK_FALSE(again.from_cache);
    CHECK(again.stored);
    CHECK_THAT(again.note, Catch::Contains(why) && Catch::Contains(stored.path));
    CHECK(same_buffer(again.buffer, truth));
    CHECK(file_bytes(stored.path) == good);  // replaced by a good entry
  };
  std::string flipped = good;
  flipped[kHeaderBytes + 1000] ^= 0x10;
  expect_recast(flipped, "checksum");
  expect_recast(good.substr(0, good.size() / 2), "truncated");
  expect_recast(good + "x", "too long");
  expect_recast("not an entry", "not an item buffer entry");
  std::string other_key = good;
  other_key[24] ^= 1;  // the key's first byte
  expect_recast(other_key, "another buffer's");
  // Right header and checksum, wrong faces (another mesh's buffer filed under this key): the rays cast again say so.
  std::string forged = good;
  for (std::size_t i = 0; i < 160 * 120; ++i) {
    std::uint32_t id;
    std::memcpy(&id, &forged[kHeaderBytes + 4 * i], 4);
    if (id != 0) id = id % mesh.num_faces() + 1;
    std::memcpy(&forged[kHeaderBytes + 4 * i], &id, 4);
  }
  const std::size_t payload = 160 * 120 * 8;
  const std::uint64_t sum = XXH3_64bits(forged.data() + kHeaderBytes, payload);
  std::memcpy(&forged[kHeaderBytes + payload], &sum, 8);
  expect_recast(forged, "disagree with this mesh and view");
}

TEST_CASE("item buffer cache: a folder that cannot be written still gives the buffer, and says why", "[raycast]") {
  const auto dir = scratch_dir("item_buffer_cache_unwritable");
  const auto not_a_folder = dir / "file";
  write_bytes(not_a_folder.string(), "a file where the cache folder should be");
  const auto mesh = mesh::box_on_ground(10, 2, 3, 4);
  const raycast::Scene scene(mesh);
  const auto sensor = camera_at({-12, -14, 8});
  const auto result = raycast::cached_item_buffer(scene, *sensor, {}, not_a_folder.string());
  CHECK_FALSE(result.from_cache);
  CHECK_FALSE(result.stored);
  CHECK_THAT(result.note, Catch::Contains("not stored in the cache"));
  CHECK(same_buffer(result.buffer, raycast::render_item_buffer(scene, *sensor)));
  CHECK(file_bytes(not_a_folder.string()) == "a file where the cache folder should be");
}
