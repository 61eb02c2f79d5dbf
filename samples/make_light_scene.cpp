// umbra-make-light-scene: the scene of the light reference (issue 14), for a path tracer to render. Buildings on
// textured ground (asphalt, paving, road lines, grass), one street narrow enough that its walls are lit mostly by
// the ground, Lambertian everywhere, a uniform sky and a sun of known irradiance; five source cameras and two new
// views, three suns from 60 to 8 degrees. umbra knows only the geometry, the cameras and the suns: the albedo and
// the light are Blender's (scripts/blender/render_light_reference.py), so that the reference is not umbra's own.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "box_scene.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/image.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "plan/acquisition.hpp"

namespace {

using namespace umbra;
using Eigen::Vector3d;
using samples::add_box;
using samples::add_quad;
using samples::write_obj;

struct Building {
  Vector3d lo, hi;
  const char* name;
  Vector3d wall, roof;
};

// block-a and block-b face each other across a 3 m street, block-c is the tallest, the shed stands alone.
const std::vector<Building> kBuildings = {
    {{-12, -10, 0}, {-4, 8, 9}, "block-a", {0.62, 0.55, 0.45}, {0.22, 0.20, 0.20}},
    {{-1, -10, 0}, {6, -2, 6}, "block-b", {0.45, 0.50, 0.58}, {0.30, 0.28, 0.25}},
    {{-1, 2, 0}, {5, 9, 12}, "block-c", {0.70, 0.68, 0.64}, {0.18, 0.18, 0.20}},
    {{9, -4, 0}, {13, 3, 3}, "shed", {0.50, 0.30, 0.25}, {0.35, 0.20, 0.15}},
};
constexpr double kGroundHalf = 100;   // the ground plane's half size: no camera sees its edge
constexpr double kTextureHalf = 40;   // the texture covers [-40, 40]², stretched beyond (uniform asphalt there)
constexpr double kTexel = 0.1;

struct Sun {
  const char* name;
  double elevation_deg, azimuth_deg;  // azimuth from +y (north) toward +x (east)
};
const std::vector<Sun> kSuns = {{"sun60", 60, 150}, {"sun30", 30, 230}, {"sun8", 8, 100}};

Vector3d toward(const Sun& s) {
  const double e = s.elevation_deg * M_PI / 180, a = s.azimuth_deg * M_PI / 180;
  return {std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e)};
}


mesh::TriangleMesh build_scene() {
  mesh::TriangleMesh m;
  m.object_names = {"ground"};
  constexpr double cell = 20;  // ground quads: small enough that per-face caches see the walls' effect
  for (double x = -kGroundHalf; x < kGroundHalf; x += cell)
    for (double y = -kGroundHalf; y < kGroundHalf; y += cell)
      add_quad(m, {Vector3d(x, y, 0), {x + cell, y, 0}, {x + cell, y + cell, 0}, {x, y + cell, 0}}, 0);
  for (std::size_t b = 0; b < kBuildings.size(); ++b) {
    const auto& [lo, hi, name, wall, roof] = kBuildings[b];
    const auto id = std::uint32_t(b + 1);
    m.object_names.push_back(name);
    add_box(m, lo, hi, id);
  }
  return m;
}


// A reproducible value in [0, 1) per integer cell and seed.
double cell_random(long i, long j, std::uint64_t seed) {
  std::uint64_t h = std::uint64_t(i) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(j) * 0xC2B2AE3D27D4EB4Full ^ seed;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return double(h >> 11) * 0x1.0p-53;
}

// Smooth noise: cell randoms bilinearly interpolated (cells of `size` metres).
double value_noise(double x, double y, double size, std::uint64_t seed) {
  const double u = x / size, v = y / size;
  const long i = long(std::floor(u)), j = long(std::floor(v));
  const double fu = u - double(i), fv = v - double(j);
  const double a = cell_random(i, j, seed), b = cell_random(i + 1, j, seed), c = cell_random(i, j + 1, seed),
               d = cell_random(i + 1, j + 1, seed);
  return (a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv;
}

bool near_building(double x, double y, double margin) {
  for (const auto& b : kBuildings)
    if (x > b.lo.x() - margin && x < b.hi.x() + margin && y > b.lo.y() - margin && y < b.hi.y() + margin) return true;
  return false;
}

// The ground's albedo (linear RGB) at (x, y): paving around the buildings, asphalt with dashed lines and a
// zebra crossing elsewhere, a lawn; uniform asphalt toward the texture's border, so that the renderer's
// stretching of the border beyond it stays uniform too.
Vector3d ground_albedo(double x, double y) {
  if (std::abs(x) > kTextureHalf - 6 || std::abs(y) > kTextureHalf - 6) return {0.13, 0.13, 0.135};
  const double grain = value_noise(x, y, 0.3, 11) - 0.5;
  if (near_building(x, y, 2.5)) {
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
  if (std::abs(y - 13) < 0.1 && std::fmod(x + 100, 6) < 3) return {0.72, 0.72, 0.70};     // centre line
  if (x > 7 && x < 11 && std::abs(y - 13) < 4 && std::fmod(x + 100, 1) < 0.5) return {0.70, 0.70, 0.68};  // zebra
  const double asphalt = 0.13 + 0.04 * (value_noise(x, y, 2.0, 3) - 0.5) + 0.03 * grain;
  return {asphalt, asphalt, 1.04 * asphalt};
}

void write_ground_texture(const std::string& path) {
  const int n = int(std::lround(2 * kTextureHalf / kTexel));
  Image<float> texture(n, n, 3);
  for (int row = 0; row < n; ++row)
    for (int col = 0; col < n; ++col) {
      // Row 0 is the image's top: the texture's v runs up, as in Blender.
      const double x = -kTextureHalf + (col + 0.5) * kTexel, y = kTextureHalf - (row + 0.5) * kTexel;
      const Vector3d a = ground_albedo(x, y);
      for (int c = 0; c < 3; ++c) texture.at(col, row, c) = float(a[c]);
    }
  io::write_image(path, texture);
}

struct CameraPlacement {
  const char* name;
  const char* role;  // "source" (a photo umbra takes as input) or "novel" (a view umbra renders)
  double elevation_deg, azimuth_deg, distance;
};
const std::vector<CameraPlacement> kCameras = {
    {"src-ne", "source", 45, 45, 48},  {"src-se", "source", 42, 135, 50}, {"src-sw", "source", 48, 225, 46},
    {"src-nw", "source", 44, 315, 50}, {"src-top", "source", 80, 20, 55}, {"new-n", "novel", 35, 0, 45},
    {"new-ssw", "novel", 58, 200, 42},
};
constexpr int kWidth = 320, kHeight = 240;
constexpr double kFocal = 300;
const Vector3d kTarget(0, 0, 2);

nlohmann::json vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json scene_description(const std::vector<io::View>& cameras) {
  nlohmann::json objects = nlohmann::json::array();
  objects.push_back({{"name", "ground"}, {"texture", "ground-albedo.exr"},
                     {"texture_extent", {-kTextureHalf, -kTextureHalf, kTextureHalf, kTextureHalf}}});
  for (const auto& b : kBuildings) objects.push_back({{"name", b.name}, {"wall", vec(b.wall)}, {"roof", vec(b.roof)}});
  nlohmann::json suns = nlohmann::json::array();
  for (const auto& s : kSuns)
    suns.push_back({{"name", s.name}, {"elevation_deg", s.elevation_deg}, {"azimuth_deg", s.azimuth_deg},
                    {"toward_sun", vec(toward(s))}});
  nlohmann::json cams = nlohmann::json::array();
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const auto& v = cameras[i];
    const auto& q = v.cam_from_world.rotation;
    cams.push_back({{"name", v.name}, {"role", kCameras[i].role}, {"width", kWidth}, {"height", kHeight},
                    {"focal_px", kFocal}, {"cam_from_world", {{"rotation", {q.w(), q.x(), q.y(), q.z()}},
                                                              {"translation", vec(v.cam_from_world.translation)}}}});
  }
  // Light in Cycles' units: a sun of this irradiance (W/m²) and a uniform sky of this radiance give a white
  // horizontal surface in the open the value (E_sun·cosθ + π·L_sky) / π.
  return {{"generator", "umbra-make-light-scene"}, {"mesh", "mesh.obj"}, {"objects", objects},
          {"sun_irradiance", 4.0}, {"sky_radiance", {0.30, 0.34, 0.42}}, {"sun_angle_deg", 0.53},
          {"diffuse_bounces", 4}, {"samples", 512}, {"suns", suns}, {"cameras", cams}};
}

void write_views(const std::string& path, const std::vector<io::View>& views) {
  TextOutput out(path);
  io::write_views(out.stream(), views, path);
  out.commit();
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-make-light-scene",
                   "Writes the light reference's scene for a path tracer: OUT/mesh.obj (ground and four buildings),\n"
                   "OUT/ground-albedo.exr (the ground's texture, linear), OUT/scene.json (albedos, sky, sun irradiance, suns,\n"
                   "cameras: what scripts/blender/render_light_reference.py renders), OUT/SUN.sun.json per sun, and per sun\n"
                   "OUT/sources.SUN.jsonl (the source cameras, their images RENDERS/CAMERA.SUN.exr) and OUT/novel.jsonl (the\n"
                   "new views, without images).");
  app.example("umbra-make-light-scene demo-out/light-scene --renders tests/data/light-reference");
  std::string out_dir, renders = "renders";
  app.add_option("OUT_DIR", out_dir, "folder to write the scene into")->required();
  app.add_option("--renders", renders, "folder of the rendered images, as the views files name them (relative: to OUT_DIR)");
  return app.run(argc, argv, [&] {
    std::filesystem::create_directories(out_dir);
    write_obj(out_dir + "/mesh.obj", build_scene());
    write_ground_texture(out_dir + "/ground-albedo.exr");
    const camera::Camera camera(camera::Model::SimplePinhole, kWidth, kHeight, {kFocal, kWidth / 2.0, kHeight / 2.0});
    std::vector<io::View> cameras;
    for (const auto& c : kCameras) {
      const double e = c.elevation_deg * M_PI / 180, a = c.azimuth_deg * M_PI / 180;
      const Vector3d eye = kTarget + c.distance * Vector3d(std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e));
      cameras.push_back(plan::virtual_view(c.name, camera, plan::look_at(eye, kTarget, Vector3d::UnitZ())));
    }
    for (const auto& s : kSuns) {
      TextOutput sun(out_dir + "/" + s.name + ".sun.json");
      sun.stream() << nlohmann::json{{"toward_sun_frame", vec(toward(s))},
                                     {"source", "umbra-make-light-scene: the light reference's sun"}}.dump(2) << '\n';
      sun.commit();
      std::vector<io::View> sources;
      for (std::size_t i = 0; i < cameras.size(); ++i)
        if (std::string(kCameras[i].role) == "source") {
          sources.push_back(cameras[i]);
          const std::filesystem::path image = std::filesystem::path(renders) / (cameras[i].name + "." + s.name + ".exr");
          sources.back().image = image.is_absolute() ? image.string() : (std::filesystem::path(out_dir) / image).string();
        }
      write_views(out_dir + "/sources." + s.name + ".jsonl", sources);
    }
    std::vector<io::View> novel;
    for (std::size_t i = 0; i < cameras.size(); ++i)
      if (std::string(kCameras[i].role) == "novel") novel.push_back(cameras[i]);
    write_views(out_dir + "/novel.jsonl", novel);
    TextOutput description(out_dir + "/scene.json");
    description.stream() << scene_description(cameras).dump(2) << '\n';
    description.commit();
  });
}
