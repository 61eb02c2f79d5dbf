// umbra-make-light-scene: the scene of the light reference (issue 14), for a path tracer to render. Buildings on
// textured ground (asphalt, paving, road lines, grass), one street narrow enough that its walls are lit mostly by
// the ground, Lambertian everywhere, a uniform sky and a sun of known irradiance; five source cameras and two new
// views, three suns from 60 to 8 degrees. umbra knows only the geometry, the cameras and the suns: the albedo and
// the light are Blender's (scripts/blender/render_light_reference.py), so that the reference is not umbra's own.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "box_scene.hpp"
#include "light_scene.hpp"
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
using samples::LightScene;
using samples::write_obj;

const Vector3d kTarget(0, 0, 2);

void write_ground_texture(const std::string& path, const LightScene& scene) {
  const int n = int(std::lround(2 * samples::kLightTextureHalf / samples::kLightTexel));
  Image<float> texture(n, n, 3);
  for (int row = 0; row < n; ++row)
    for (int col = 0; col < n; ++col) {
      // Row 0 is the image's top: the texture's v runs up, as in Blender.
      const double x = -samples::kLightTextureHalf + (col + 0.5) * samples::kLightTexel;
      const double y = samples::kLightTextureHalf - (row + 0.5) * samples::kLightTexel;
      const Vector3d a = samples::ground_albedo(scene, x, y);
      for (int c = 0; c < 3; ++c) texture.at(col, row, c) = float(a[c]);
    }
  io::write_image(path, texture);
}

nlohmann::json vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json building_description(const samples::LightBuilding& b) {
  nlohmann::json j = {{"name", b.name}, {"wall", vec(b.wall)}, {"roof", vec(b.roof)}};
  if (b.gable_pitch_deg > 0) j["gable_pitch_deg"] = b.gable_pitch_deg;
  if (b.wall_texture_contrast > 0)
    j["wall_texture"] = {{"kind", "noise"}, {"contrast", b.wall_texture_contrast}, {"scale_m", b.wall_texture_scale}};
  return j;
}

nlohmann::json scene_description(const LightScene& scene, const std::vector<io::View>& cameras) {
  using samples::kLightTextureHalf;
  nlohmann::json objects = nlohmann::json::array();
  objects.push_back({{"name", "ground"}, {"texture", "ground-albedo.exr"},
                     {"texture_extent", {-kLightTextureHalf, -kLightTextureHalf, kLightTextureHalf, kLightTextureHalf}}});
  for (const auto& b : scene.buildings) objects.push_back(building_description(b));
  nlohmann::json suns = nlohmann::json::array();
  for (const auto& s : scene.suns)
    suns.push_back({{"name", s.name}, {"elevation_deg", s.elevation_deg}, {"azimuth_deg", s.azimuth_deg},
                    {"toward_sun", vec(samples::toward(s))}});
  nlohmann::json cams = nlohmann::json::array();
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const auto& v = cameras[i];
    const auto& q = v.cam_from_world.rotation;
    cams.push_back({{"name", v.name}, {"role", scene.cameras[i].role}, {"width", v.width()},
                    {"height", v.height()}, {"focal_px", v.camera->params()[0]},
                    {"cam_from_world", {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"translation", vec(v.cam_from_world.translation)}}}});
  }
  // Light in Cycles' units: a sun of this irradiance (W/m²) and a uniform sky of this radiance give a white
  // horizontal surface in the open the value (E_sun·cosθ + π·L_sky) / π.
  nlohmann::json j = {{"generator", "umbra-make-light-scene"}, {"mesh", "mesh.obj"}, {"objects", objects},
                      {"sun_irradiance", scene.sun_irradiance}, {"sky_radiance", vec(scene.sky_radiance)},
                      {"sun_angle_deg", 0.53}, {"diffuse_bounces", 4}, {"samples", 512}, {"suns", suns}, {"cameras", cams}};
  if (scene.seed != 0) {  // the classic scene's file stays as its reference was rendered from
    j["family_seed"] = scene.seed;
    j["pixel_filter"] = {{"type", scene.pixel_filter}, {"width_px", scene.filter_width}};
  }
  return j;
}

void write_views(const std::string& path, const std::vector<io::View>& views) {
  TextOutput out(path);
  io::write_views(out.stream(), views, path);
  out.commit();
}

std::vector<io::View> place_cameras(const LightScene& scene) {
  using samples::kLightFocal, samples::kLightWidth, samples::kLightHeight;
  std::vector<io::View> cameras;
  for (const auto& c : scene.cameras) {
    const int width = int(std::lround(kLightWidth * c.resolution)), height = int(std::lround(kLightHeight * c.resolution));
    const camera::Camera camera(camera::Model::SimplePinhole, width, height,
                                {kLightFocal * c.resolution, width / 2.0, height / 2.0});
    const double e = c.elevation_deg * M_PI / 180, a = c.azimuth_deg * M_PI / 180;
    const Vector3d eye = kTarget + c.distance * Vector3d(std::cos(e) * std::sin(a), std::cos(e) * std::cos(a), std::sin(e));
    // Looking straight down, image up is north.
    const Vector3d up = c.elevation_deg > 89.9 ? Vector3d::UnitY() : Vector3d::UnitZ();
    cameras.push_back(plan::virtual_view(c.name, camera, plan::look_at(eye, kTarget, up)));
  }
  return cameras;
}

void write_scene(const LightScene& scene, const std::string& out_dir, const std::string& renders) {
  std::filesystem::create_directories(out_dir);
  write_obj(out_dir + "/mesh.obj", samples::build_light_mesh(scene));
  write_ground_texture(out_dir + "/ground-albedo.exr", scene);
  const std::vector<io::View> cameras = place_cameras(scene);
  for (const auto& s : scene.suns) {
    TextOutput sun(out_dir + "/" + s.name + ".sun.json");
    sun.stream() << nlohmann::json{{"toward_sun_frame", vec(samples::toward(s))},
                                   {"source", "umbra-make-light-scene: the light reference's sun"}}.dump(2) << '\n';
    sun.commit();
    std::vector<io::View> sources;
    for (std::size_t i = 0; i < cameras.size(); ++i)
      if (scene.cameras[i].role == "source") {
        sources.push_back(cameras[i]);
        const std::filesystem::path image = std::filesystem::path(renders) / (cameras[i].name + "." + s.name + ".exr");
        sources.back().image = image.is_absolute() ? image.string() : (std::filesystem::path(out_dir) / image).string();
      }
    write_views(out_dir + "/sources." + s.name + ".jsonl", sources);
  }
  std::vector<io::View> novel;
  for (std::size_t i = 0; i < cameras.size(); ++i)
    if (scene.cameras[i].role == "novel") novel.push_back(cameras[i]);
  write_views(out_dir + "/novel.jsonl", novel);
  TextOutput description(out_dir + "/scene.json");
  description.stream() << scene_description(scene, cameras).dump(2) << '\n';
  description.commit();
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-make-light-scene",
                   "Writes a light reference's scene for a path tracer: OUT/mesh.obj (ground and buildings),\n"
                   "OUT/ground-albedo.exr (the ground's texture, linear), OUT/scene.json (albedos, sky, sun irradiance, suns,\n"
                   "cameras: what scripts/blender/render_light_reference.py renders), OUT/SUN.sun.json per sun, and per sun\n"
                   "OUT/sources.SUN.jsonl (the source cameras, their images RENDERS/CAMERA.SUN.exr) and OUT/novel.jsonl (the\n"
                   "new views, without images). Without --family: the classic scene (four buildings, one narrow street, suns\n"
                   "of 60, 30 and 8 degrees); --family SEED: one scene of the family (a street 3-14 m wide between two rows\n"
                   "of flat and gable-roofed buildings 3-26 m high, albedos 0.05-0.8 with coloured, textured walls, a sky\n"
                   "from blue to grey, suns of 5-18, 22-42 and 48-70 degrees, new views from nadir to 10 degrees high).");
  app.example("umbra-make-light-scene demo-out/light-scene --renders tests/data/light-reference");
  app.example("umbra-make-light-scene demo-out/family-1001 --family 1001 --renders tests/data/light-family/1001");
  std::string out_dir, renders = "renders";
  std::uint64_t seed = 0;
  app.add_option("OUT_DIR", out_dir, "folder to write the scene into")->required();
  app.add_option("--renders", renders, "folder of the rendered images, as the views files name them (relative: to OUT_DIR)");
  app.add_option("--family", seed, "a scene of the family, drawn from this seed (1 or more; 0: the classic scene). Seeds\n"
                 "less than about 200 apart share draws: take them 1000 apart for scenes that owe each other nothing");
  return app.run(argc, argv, [&] {
    write_scene(seed == 0 ? samples::classic_light_scene() : samples::family_light_scene(seed), out_dir, renders);
  });
}
