// Sky visibility and bounced light against analytic values: open ground sees the whole sky; ground in front of a
// long wall sees less, by the cosine-weighted integral of the elevation the wall hides; a point on the wall sees
// half the sky and gets half of the ground's outgoing light.
#include <catch2/catch.hpp>

#include <unistd.h>
#include <xxhash.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "light/environment.hpp"
#include "light/interreflection.hpp"
#include "light/sky_field.hpp"
#include "light/sky_field_cache.hpp"
#include "light/surface_grid.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

using namespace umbra;
using Eigen::Vector3d;

namespace {

// Cosine-weighted sky visibility of the ground at distance d in front of a long wall of height H: toward azimuth φ
// (from the wall's normal) the wall hides elevations up to α(φ) = atan(H·cos φ / d), a share (1/π)∫ sin²α(φ)/2 dφ.
double ground_visibility(double d, double H) {
  double hidden = 0;
  const int steps = 400;
  for (int k = 0; k < steps; ++k) {
    const double phi = -M_PI / 2 + (k + 0.5) * M_PI / steps;
    hidden += std::pow(std::sin(std::atan(H * std::cos(phi) / d)), 2) / 2 * (M_PI / steps);
  }
  return 1 - hidden / M_PI;
}

void add_quad(mesh::TriangleMesh& m, const std::array<Vector3d, 4>& c, std::uint32_t object) {
  const auto base = std::uint32_t(m.vertices.size());
  for (const auto& v : c) m.vertices.push_back(v);
  m.faces.push_back({base, base + 1, base + 2});
  m.faces.push_back({base, base + 2, base + 3});
  m.object_ids.push_back(object);
  m.object_ids.push_back(object);
  m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
  m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
}

// Ground z = 0 over [-L, L]² (normal up), and a wall x = 0 facing +x, height H, over y in [-L, L].
mesh::TriangleMesh ground_and_wall(double L, double H) {
  mesh::TriangleMesh m;
  m.object_names = {"ground", "wall"};
  add_quad(m, {Vector3d(-L, -L, 0), {L, -L, 0}, {L, L, 0}, {-L, L, 0}}, 0);
  add_quad(m, {Vector3d(0, -L, 0), {0, L, 0}, {0, L, H}, {0, -L, H}}, 1);
  return m;
}

}  // namespace

TEST_CASE("surface grid: lattice indices and linear interpolation", "[light]") {
  mesh::TriangleMesh m;
  m.vertices = {{0, 0, 0}, {4, 0, 0}, {0, 4, 0}};
  m.faces = {{0, 1, 2}};
  m.object_ids = {0};
  const auto grid = light::make_surface_grid(m, 1.0);
  REQUIRE(grid.resolution[0] == 6);  // longest edge 4√2 = 5.66
  REQUIRE(grid.size() == 28);
  // A linear function on the samples is reproduced exactly anywhere on the face.
  std::vector<float> values(grid.size());
  for (int j = 0; j <= 6; ++j)
    for (int i = 0; i + j <= 6; ++i) values[grid.index(0, i, j)] = float(2 * i - 3 * j + 1);
  for (const auto& [b1, b2] : std::vector<std::pair<double, double>>{{0.1, 0.2}, {0.5, 0.49}, {0.0, 1.0}, {0.33, 0.33}, {0.9, 0.05}}) {
    const float v = grid.interpolate(values, grid.weights(0, b1, b2));
    CHECK(v == Approx(2 * 6 * b1 - 3 * 6 * b2 + 1).margin(1e-4));
  }
  const Eigen::Vector2d b = light::barycentric(m, 0, Vector3d(1, 2, 0.5));
  CHECK(b.x() == Approx(0.25));
  CHECK(b.y() == Approx(0.5));
}

TEST_CASE("sky field: visibility of open ground, a wall and the ground at its foot", "[light]") {
  const double L = 400, H = 10;
  const auto mesh = ground_and_wall(L, H);
  const raycast::Scene scene(mesh);
  light::SkyOptions options;
  options.spacing = 2;
  options.rays = 256;
  // A grid that fine on 800 m faces is capped at 256 per edge: ~3 m apart.
  const auto field = light::compute_sky_field(scene, options);
  const light::Environment probe(scene, light::LightTerms{}, Vector3d::UnitZ());
  auto visibility_at = [&](std::uint32_t face, const Vector3d& p) {
    const Eigen::Vector2d b = light::barycentric(mesh, face, p);
    return field.grid.interpolate(field.visibility, field.grid.weights(face, b.x(), b.y()));
  };
  const std::uint32_t ground = 0, wall = 3;  // faces 0-1 ground, 2-3 wall
  CHECK(light::barycentric(mesh, wall, Vector3d(0, 0, 5)).allFinite());
  // Open ground far from the wall, behind it (x < 0): the whole sky.
  CHECK(visibility_at(ground, Vector3d(-200, 100, 0)) == Approx(1).margin(0.01));
  // Ground at distance d in front of a long wall of height H: toward azimuth φ (from the wall's normal) the wall
  // hides elevations up to α(φ) = atan(H·cos φ / d); the cosine-weighted share hidden is (1/π)∫ sin²α(φ)/2 dφ.
  for (const double d : {5.0, 10.0, 30.0}) {
    const double expected = ground_visibility(d, H);
    INFO("distance " << d);
    CHECK(visibility_at(ground, Vector3d(d, 0, 0)) == Approx(expected).margin(0.02));
  }
  // Mid-height on the wall: the ground hides the lower half of its hemisphere.
  CHECK(visibility_at(wall, Vector3d(0, 0, 5)) == Approx(0.5).margin(0.03));
}

TEST_CASE("interreflection: a wall on sunlit ground gets half the ground's outgoing light", "[light]") {
  const double L = 400, H = 10;
  const auto mesh = ground_and_wall(L, H);
  const raycast::Scene scene(mesh);
  light::SkyOptions options;
  options.rays = 256;
  options.target_samples = 20000;
  const auto field = light::compute_sky_field(scene, options);
  // Ground of reflectance 0.5, wall black: one bounce from the ground onto the wall.
  std::vector<float> albedo(field.grid.size() * 1, 0.0f);
  for (std::size_t f = 0; f < 2; ++f)
    for (std::size_t s = field.grid.first[f]; s < field.grid.first[f + 1]; ++s) albedo[s] = 0.5f;
  // The sun straight behind the viewer of the wall, 45° up, from +x: the ground in front is lit, cosθ = 0.707.
  const Vector3d sun = Vector3d(1, 0, 1).normalized();
  const auto bounce = light::compute_bounce(scene, field, albedo, 1, sun, 1);
  const auto w = field.grid.weights(3, light::barycentric(mesh, 3, Vector3d(0, 0, 5)).x(),
                                    light::barycentric(mesh, 3, Vector3d(0, 0, 5)).y());
  // Sun part: half the hemisphere sees ground lit at cos 45° (the wall's own shadow falls behind it).
  CHECK(bounce.at(bounce.from_sun, w, 0) == Approx(0.5 * 0.5 * std::sqrt(0.5)).margin(0.01));
  // Sky part: ρ/π ∫ V_ground cos dω over the directions that meet the ground, from height 5: a ray at depression
  // β and azimuth φ lands (5/tan β)·cos φ in front of the wall.
  double expected = 0;
  const int steps = 200;
  for (int i = 0; i < steps; ++i)
    for (int k = 0; k < steps; ++k) {
      const double beta = (i + 0.5) * (M_PI / 2) / steps, phi = -M_PI / 2 + (k + 0.5) * M_PI / steps;
      const double d = 5 / std::tan(beta) * std::cos(phi);
      expected += ground_visibility(std::max(d, 1e-3), H) * std::cos(beta) * std::cos(phi) * std::cos(beta) *
                  (M_PI / 2 / steps) * (M_PI / steps);
    }
  expected *= 0.5 / M_PI;
  CHECK(bounce.at(bounce.from_sky, w, 0) == Approx(expected).margin(0.01));
}

TEST_CASE("interreflection: the reflectance on the model from an albedo image", "[light]") {
  const auto mesh = ground_and_wall(40, 10);
  const raycast::Scene scene(mesh);
  const auto grid = light::make_surface_grid(mesh, 1.0);
  // A camera in front of the wall, looking at it and the ground before it.
  const camera::Camera camera(camera::Model::SimplePinhole, 200, 150, {150, 100, 75});
  Eigen::Matrix3d r;
  const Vector3d forward = Vector3d(-1, 0, -0.4).normalized(), right(0, 1, 0);
  r.row(0) = right;
  r.row(1) = forward.cross(right);  // down
  r.row(2) = forward;
  const Vector3d eye(30, 0, 12);
  const Rigid3 cam_from_world{Eigen::Quaterniond(r), -(r * eye)};
  const sensor::CentralSensor sensor(camera, cam_from_world);
  const auto buffer = raycast::render_item_buffer(scene, sensor);
  Image<float> albedo(200, 150, 1, NAN);
  std::size_t wall_px = 0;
  for (int y = 0; y < 150; ++y)
    for (int x = 0; x < 200; ++x) {
      const auto id = buffer.ids.at(x, y);
      if (id) albedo.at(x, y) = mesh.object_ids[id - 1] == 1 ? 0.6f : 0.2f;
      wall_px += id && mesh.object_ids[id - 1] == 1;
    }
  REQUIRE(wall_px > 1000);
  const auto rho = light::albedo_on_grid(grid, mesh, {{&sensor, &albedo, &buffer.ids, 1.0}}, 1);
  double wall = 0, ground = 0;
  std::size_t nw = 0, ng = 0;
  for (std::size_t f = 0; f < 4; ++f)
    for (std::size_t s = grid.first[f]; s < grid.first[f + 1]; ++s) (f < 2 ? ground : wall) += rho[s], ++(f < 2 ? ng : nw);
  CHECK(wall / double(nw) == Approx(0.6).margin(1e-3));
  CHECK(ground / double(ng) == Approx(0.2).margin(1e-3));
}

TEST_CASE("sky field and bounced light: extreme cases stay finite", "[light][extreme]") {
  auto mesh = ground_and_wall(20, 5);
  // A degenerate face (three times the same vertex) and a needle: no area, no normal to speak of.
  const auto base = std::uint32_t(mesh.vertices.size());
  mesh.vertices.push_back({3, 3, 0});
  mesh.vertices.push_back({3, 3, 0});
  mesh.vertices.push_back({3, 3 + 1e-9, 1e-9});
  mesh.faces.push_back({base, base + 1, base + 2});
  mesh.object_ids.push_back(0);
  mesh.source_faces.push_back(4);
  const raycast::Scene scene(mesh);
  light::SkyOptions options;
  options.rays = 32;
  options.target_samples = 5000;
  const auto field = light::compute_sky_field(scene, options);
  for (const float v : field.visibility) REQUIRE((v >= 0 && v <= 1));
  std::vector<float> albedo(field.grid.size(), 0.8f);
  // The sun below the horizon and the sun edge-on to the wall: nothing lit by it, or lit at cos 0.
  for (const Vector3d& sun : {Vector3d(0, 0, -1), Vector3d(0, 1, 0), Vector3d(1, 0, 1e-3).normalized()}) {
    const auto bounce = light::compute_bounce(scene, field, albedo, 1, sun, 3);
    for (std::size_t s = 0; s < field.grid.size(); ++s) {
      REQUIRE(std::isfinite(bounce.from_sky[s]));
      REQUIRE(std::isfinite(bounce.from_sun[s]));
      REQUIRE(bounce.from_sky[s] >= 0);
    }
    if (sun.z() < 0) {
      double total = 0;
      for (const float v : bounce.from_sun) total += v;
      CHECK(total == 0);
    }
  }
  // A point on the degenerate face: weights fall back to its centre, finite.
  const auto w = field.grid.weights(4, NAN, NAN);
  CHECK(std::isfinite(field.grid.interpolate(field.visibility, w)));
  CHECK_THROWS_WITH(light::compute_bounce(scene, field, albedo, 1, Vector3d::UnitZ(), 0), Catch::Contains("bounces"));
  CHECK_THROWS_WITH(light::compute_bounce(scene, field, std::vector<float>(3, 0.5f), 1, Vector3d::UnitZ(), 1),
                    Catch::Contains("one value per sample"));
}

TEST_CASE("pseudo-albedo with terms: no light in shade leaves no albedo, never an infinity", "[light][extreme]") {
  light::LightModel model;
  model.cos_theta1 = 0.8;
  light::ChannelLight l;
  l.a = 0.3, l.b = (1 - 0.3) / 0.8, l.u = 0, l.v = 0.3;
  model.channels = {l};
  model.terms.sky = "rays";
  const int w = 8, h = 4;
  shadow::ShadowBuffer buffer;
  buffer.mask = Image<std::uint8_t>(w, h, 1, shadow::kCast);
  buffer.delta_cos = Image<float>(w, h, 1, 0.f);
  buffer.cos_up = Image<float>(w, h, 1, 1.f);
  light::PixelTerms terms;
  terms.visibility = Image<float>(w, h, 1, 0.f);  // a closed corner: no sky
  Image<float> image(w, h, 1, 0.2f);
  image.at(0, 0) = 0;      // black
  image.at(1, 0) = 1e30f;  // saturated beyond reason
  terms.visibility.at(2, 0) = 0.5f;
  terms.visibility.at(1, 0) = 0.5f;
  const auto result = light::pseudo_albedo(image, buffer, model, &terms);
  CHECK(result.albedo.at(2, 0) == Approx(0.2 / (0.3 * 0.5)));
  CHECK(result.out_of_range.at(1, 0) == 255);  // 1e30 / 0.15 is out of any normal range
  for (const float a : result.albedo.pixels) CHECK(!std::isinf(a));
  CHECK(std::isnan(result.albedo.at(3, 2)));
  // The terms a light file names must come with their field.
  CHECK_THROWS_WITH(light::pseudo_albedo(image, buffer, model, nullptr), Catch::Contains("sky field"));
}

TEST_CASE("sky field cache: stored once, read back to the bit, damaged or forged entries cast again", "[light]") {
  const auto mesh = ground_and_wall(40, 10);
  const raycast::Scene scene(mesh);
  light::SkyOptions options;
  options.spacing = 2;
  const std::string dir = std::filesystem::temp_directory_path() / ("umbra-sky-cache-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto first = light::cached_sky_field(scene, options, dir);
  CHECK(!first.from_cache);
  CHECK(first.stored);
  CHECK(first.note.empty());
  const auto again = light::cached_sky_field(scene, options, dir);
  REQUIRE(again.from_cache);
  CHECK(again.field.visibility == first.field.visibility);
  CHECK(again.field.rays == first.field.rays);
  CHECK(again.field.hits_first == first.field.hits_first);
  REQUIRE(again.field.hits.size() == first.field.hits.size());
  CHECK(std::memcmp(again.field.hits.data(), first.field.hits.data(), first.field.hits.size() * sizeof(light::GatherHit)) == 0);
  CHECK(light::face_agrees(scene, again.field, 2));

  // Other options, another entry.
  light::SkyOptions more = options;
  more.rays = 32;
  CHECK(light::cached_sky_field(scene, more, dir).path != first.path);

  auto bytes_of = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto write_bytes = [](const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  };
  const std::string good = bytes_of(first.path);
  // A flipped byte in the visibility: the checksum fails.
  std::string damaged = good;
  damaged[56 + 10] ^= 0x40;
  write_bytes(first.path, damaged);
  auto read = light::cached_sky_field(scene, options, dir);
  CHECK(!read.from_cache);
  CHECK_THAT(read.note, Catch::Contains("checksum"));
  CHECK(bytes_of(first.path) == good);  // cast again and stored over it
  // Truncated.
  write_bytes(first.path, good.substr(0, good.size() / 2));
  read = light::cached_sky_field(scene, options, dir);
  CHECK(!read.from_cache);
  CHECK_THAT(read.note, Catch::Contains("truncated"));
  // Forged: every visibility halved and the checksum made again: the faces cast again disagree.
  std::string forged = good;
  std::uint64_t samples = 0;
  std::memcpy(&samples, forged.data() + 32, sizeof samples);
  std::vector<float> v(samples);
  std::memcpy(v.data(), forged.data() + 56, samples * sizeof(float));
  for (auto& x : v) x *= 0.5f;
  std::memcpy(forged.data() + 56, v.data(), samples * sizeof(float));
  const std::uint64_t sum = XXH3_64bits(forged.data() + 56, forged.size() - 56 - sizeof(std::uint64_t));
  std::memcpy(forged.data() + forged.size() - sizeof sum, &sum, sizeof sum);
  write_bytes(first.path, forged);
  read = light::cached_sky_field(scene, options, dir);
  CHECK(!read.from_cache);
  CHECK_THAT(read.note, Catch::Contains("disagree"));
  CHECK(read.field.visibility == first.field.visibility);
  // A folder that cannot be written: the field is cast all the same, and the note says so.
  const std::string blocked = dir + "/a-file";
  write_bytes(blocked, "not a folder");
  read = light::cached_sky_field(scene, options, blocked + "/inside");
  CHECK(!read.stored);
  CHECK_THAT(read.note, Catch::Contains("not stored"));
  CHECK(read.field.visibility == first.field.visibility);
  std::filesystem::remove_all(dir);
}
