// The classic light scene and what every light scene shares: its mesh and its ground's albedo.
#include "light_scene.hpp"

#include <cmath>

#include "box_scene.hpp"

namespace umbra::samples {

using Eigen::Vector3d;

LightScene classic_light_scene() {
  LightScene s;
  // block-a and block-b face each other across a 3 m street, block-c is the tallest, the shed stands alone.
  s.buildings = {
      {{-12, -10, 0}, {-4, 8, 9}, "block-a", {0.62, 0.55, 0.45}, {0.22, 0.20, 0.20}},
      {{-1, -10, 0}, {6, -2, 6}, "block-b", {0.45, 0.50, 0.58}, {0.30, 0.28, 0.25}},
      {{-1, 2, 0}, {5, 9, 12}, "block-c", {0.70, 0.68, 0.64}, {0.18, 0.18, 0.20}},
      {{9, -4, 0}, {13, 3, 3}, "shed", {0.50, 0.30, 0.25}, {0.35, 0.20, 0.15}},
  };
  s.suns = {{"sun60", 60, 150}, {"sun30", 30, 230}, {"sun8", 8, 100}};
  s.cameras = {
      {"src-ne", "source", 45, 45, 48},  {"src-se", "source", 42, 135, 50}, {"src-sw", "source", 48, 225, 46},
      {"src-nw", "source", 44, 315, 50}, {"src-top", "source", 80, 20, 55}, {"new-n", "novel", 35, 0, 45},
      {"new-ssw", "novel", 58, 200, 42},
  };
  return s;
}

Vector3d toward(const LightSun& s) {
  const double e = s.elevation_deg * M_PI / 180, a = s.azimuth_deg * M_PI / 180;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}

namespace {

void add_triangle(mesh::TriangleMesh& m, const Vector3d& a, const Vector3d& b, const Vector3d& c, std::uint32_t object) {
  const auto base = std::uint32_t(m.vertices.size());
  m.vertices.insert(m.vertices.end(), {a, b, c});
  m.faces.push_back({base, base + 1, base + 2});
  m.object_ids.push_back(object);
  m.source_faces.push_back(std::uint32_t(m.source_faces.size()));
}

// Four walls up to the eaves and a gable roof over them: two slopes meeting at the ridge, two triangular gable
// ends (walls) under it. Every face faces out.
void add_gable_building(mesh::TriangleMesh& m, const LightBuilding& b, std::uint32_t object) {
  const double x0 = b.lo.x(), y0 = b.lo.y(), x1 = b.hi.x(), y1 = b.hi.y(), z = b.hi.z();
  add_quad(m, {Vector3d(x0, y0, 0), {x1, y0, 0}, {x1, y0, z}, {x0, y0, z}}, object);  // -y
  add_quad(m, {Vector3d(x1, y0, 0), {x1, y1, 0}, {x1, y1, z}, {x1, y0, z}}, object);  // +x
  add_quad(m, {Vector3d(x1, y1, 0), {x0, y1, 0}, {x0, y1, z}, {x1, y1, z}}, object);  // +y
  add_quad(m, {Vector3d(x0, y1, 0), {x0, y0, 0}, {x0, y0, z}, {x0, y1, z}}, object);  // -x
  const double slope = std::tan(b.gable_pitch_deg * M_PI / 180);
  if (b.ridge_along_x) {
    const double yc = (y0 + y1) / 2, top = z + slope * (y1 - y0) / 2;
    add_quad(m, {Vector3d(x0, y0, z), {x1, y0, z}, {x1, yc, top}, {x0, yc, top}}, object);  // slope facing -y
    add_quad(m, {Vector3d(x1, y1, z), {x0, y1, z}, {x0, yc, top}, {x1, yc, top}}, object);  // slope facing +y
    add_triangle(m, {x1, y0, z}, {x1, y1, z}, {x1, yc, top}, object);                        // gable end +x
    add_triangle(m, {x0, y1, z}, {x0, y0, z}, {x0, yc, top}, object);                        // gable end -x
  } else {
    const double xc = (x0 + x1) / 2, top = z + slope * (x1 - x0) / 2;
    add_quad(m, {Vector3d(x1, y0, z), {x1, y1, z}, {xc, y1, top}, {xc, y0, top}}, object);  // slope facing +x
    add_quad(m, {Vector3d(x0, y1, z), {x0, y0, z}, {xc, y0, top}, {xc, y1, top}}, object);  // slope facing -x
    add_triangle(m, {x0, y0, z}, {x1, y0, z}, {xc, y0, top}, object);                        // gable end -y
    add_triangle(m, {x1, y1, z}, {x0, y1, z}, {xc, y1, top}, object);                        // gable end +y
  }
}

// The classic ground: paving around the buildings, asphalt with dashed lines and a zebra crossing elsewhere, a
// lawn; uniform asphalt toward the texture's border, so that the renderer's stretching of the border stays uniform.
Vector3d classic_ground_albedo(const LightScene& scene, double x, double y) {
  if (std::abs(x) > kLightTextureHalf - 6 || std::abs(y) > kLightTextureHalf - 6) return {0.13, 0.13, 0.135};
  const double grain = value_noise(x, y, 0.3, 11) - 0.5;
  if (near_building(scene, x, y, 2.5)) {
    const long i = long(std::floor(x / 0.5)), j = long(std::floor(y / 0.5));
    const double fx = x / 0.5 - double(i), fy = y / 0.5 - double(j);
    if (fx < 0.06 || fy < 0.06) return {0.17, 0.16, 0.15};  // grout
    const double tile = 0.28 + 0.14 * cell_random(i, j, 7) + 0.03 * grain;
    return {tile, 0.96 * tile, 0.9 * tile};
  }
  if (x > 15 && x < 28 && y > -25 && y < -8) {
    const double g = 0.8 + 0.4 * value_noise(x, y, 0.8, 5);
    return {0.07 * g, 0.17 * g, 0.05 * g};
  }
  if (std::abs(y - 13) < 0.1 && std::fmod(x + 100, 6) < 3) return {0.72, 0.72, 0.70};                     // centre line
  if (x > 7 && x < 11 && std::abs(y - 13) < 4 && std::fmod(x + 100, 1) < 0.5) return {0.70, 0.70, 0.68};  // zebra
  const double asphalt = 0.13 + 0.04 * (value_noise(x, y, 2.0, 3) - 0.5) + 0.03 * grain;
  return {asphalt, asphalt, 1.04 * asphalt};
}

}  // namespace

bool near_building(const LightScene& scene, double x, double y, double margin) {
  for (const auto& b : scene.buildings)
    if (x > b.lo.x() - margin && x < b.hi.x() + margin && y > b.lo.y() - margin && y < b.hi.y() + margin) return true;
  return false;
}

mesh::TriangleMesh build_light_mesh(const LightScene& scene) {
  mesh::TriangleMesh m;
  m.object_names = {"ground"};
  constexpr double cell = 20;  // ground quads: small enough that per-face caches see the walls' effect
  for (double x = -kLightGroundHalf; x < kLightGroundHalf; x += cell)
    for (double y = -kLightGroundHalf; y < kLightGroundHalf; y += cell)
      add_quad(m, {Vector3d(x, y, 0), {x + cell, y, 0}, {x + cell, y + cell, 0}, {x, y + cell, 0}}, 0);
  for (std::size_t k = 0; k < scene.buildings.size(); ++k) {
    const auto& b = scene.buildings[k];
    const auto id = std::uint32_t(k + 1);
    m.object_names.push_back(b.name);
    if (b.gable_pitch_deg > 0)
      add_gable_building(m, b, id);
    else
      add_box(m, b.lo, b.hi, id);
  }
  return m;
}

Vector3d ground_albedo(const LightScene& scene, double x, double y) {
  return scene.seed == 0 ? classic_ground_albedo(scene, x, y) : family_ground_albedo(scene, x, y);
}

double cell_random(long i, long j, std::uint64_t seed) {
  std::uint64_t h = std::uint64_t(i) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(j) * 0xC2B2AE3D27D4EB4Full ^ seed;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return double(h >> 11) * 0x1.0p-53;
}

double value_noise(double x, double y, double size, std::uint64_t seed) {
  const double u = x / size, v = y / size;
  const long i = long(std::floor(u)), j = long(std::floor(v));
  const double fu = u - double(i), fv = v - double(j);
  const double a = cell_random(i, j, seed), b = cell_random(i + 1, j, seed), c = cell_random(i, j + 1, seed),
               d = cell_random(i + 1, j + 1, seed);
  return (a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv;
}

}  // namespace umbra::samples
