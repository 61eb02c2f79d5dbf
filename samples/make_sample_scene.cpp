// umbra-make-sample: writes the project's own sample scene, so the demo runs without ../shared.
// A few box buildings on a ground plane (OBJ, one group per object), four photos of it rendered by ray casting
// (procedural albedo, Lambertian sun with cast shadows, mild OPENCV lens distortion), and the COLMAP text model
// of those photos (cameras, images, points3D with observations of the boxes' corners, noised by <= 0.5 px).
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "box_scene.hpp"
#include "common/tool_app.hpp"
#include "core/atomic_file.hpp"
#include "core/progress.hpp"
#include "io/colmap_model.hpp"
#include "io/image.hpp"
#include "mesh/mesh.hpp"
#include "raycast/scene.hpp"

namespace {

using namespace umbra;
using Eigen::Vector3d;
using samples::add_box;
using samples::add_quad;
using samples::write_obj;

struct Box {
  Vector3d lo, hi;
  const char* name;
};

const std::vector<Box> kBoxes = {
    {{-6, -4, 0}, {-1, 2, 6}, "tower"},
    {{1, -5, 0}, {7, -1, 3}, "hall"},
    {{2, 2, 0}, {5, 6, 4.5}, "house"},
};


mesh::TriangleMesh build_scene() {
  mesh::TriangleMesh m;
  m.object_names = {"ground"};
  add_quad(m, {Vector3d(-15, -15, 0), {15, -15, 0}, {15, 15, 0}, {-15, 15, 0}}, 0);
  for (std::size_t b = 0; b < kBoxes.size(); ++b) {
    const auto& [lo, hi, name] = kBoxes[b];
    const auto id = std::uint32_t(b + 1);
    m.object_names.push_back(name);
    add_box(m, lo, hi, id);
  }
  return m;
}


Rigid3 look_at(const Vector3d& eye, const Vector3d& target) {
  const Vector3d forward = (target - eye).normalized();
  const Vector3d right = forward.cross(Vector3d::UnitZ()).normalized();
  const Vector3d down = forward.cross(right);
  Eigen::Matrix3d r;
  r.row(0) = right;
  r.row(1) = down;
  r.row(2) = forward;
  Rigid3 cam_from_world;
  cam_from_world.rotation = Eigen::Quaterniond(r);
  cam_from_world.translation = -(r * eye);
  return cam_from_world;
}

// Procedural albedo: a checker on the ground, storeys of windows on the walls, plain roofs.
Vector3d albedo(std::uint32_t object, const Vector3d& p, const Vector3d& n) {
  if (object == 0) {
    const bool dark = (int(std::floor(p.x() / 1.5)) + int(std::floor(p.y() / 1.5))) % 2 == 0;
    return dark ? Vector3d(0.35, 0.33, 0.28) : Vector3d(0.55, 0.52, 0.45);
  }
  const Vector3d base = object == 1 ? Vector3d(0.75, 0.55, 0.45) : object == 2 ? Vector3d(0.6, 0.65, 0.7) : Vector3d(0.8, 0.75, 0.55);
  if (n.z() > 0.5) return 0.6 * base;
  const double along = std::abs(n.x()) > 0.5 ? p.y() : p.x();
  const bool window = std::fmod(std::abs(along) + 0.25, 1.5) < 0.7 && std::fmod(p.z(), 1.5) > 0.5 && std::fmod(p.z(), 1.5) < 1.2;
  return window ? Vector3d(0.15, 0.18, 0.25) : base;
}

// The light of the photos: I = albedo · (ambient + direct · δ·cosθ), sRGB-encoded.
constexpr double kAmbient = 0.35, kDirect = 0.65;

// sRGB encoding, as cameras write 8-bit photos.
std::uint8_t to_u8(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double encoded = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
  return std::uint8_t(std::clamp(std::lround(255 * encoded), 0L, 255L));
}

// The sun as a sun file (what umbra-sun writes), so that the pipelines read it instead of pasting numbers.
void write_sun_file(const std::string& path, const Vector3d& toward_sun) {
  TextOutput out(path);
  out.stream() << nlohmann::json{{"toward_sun_frame", {toward_sun.x(), toward_sun.y(), toward_sun.z()}},
                                 {"source", "umbra-make-sample: the sun its photos were lit by"}}.dump(2)
               << '\n';
  out.commit();
}

// Shadow pairs for umbra-sun --from-shadows: each box's top corners and where their shadows fall on the ground
// plane, given as the pixel of the tip in every photo that sees it on the ground (not hidden, not on a box).
void write_shadow_pairs(const std::string& path, const raycast::Scene& scene, const mesh::TriangleMesh& mesh,
                        const camera::Camera& cam, const io::ColmapModel& model, const Vector3d& sun) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& b : kBoxes)
    for (int c = 0; c < 4; ++c) {
      const Vector3d corner(c & 1 ? b.hi.x() : b.lo.x(), c & 2 ? b.hi.y() : b.lo.y(), b.hi.z());
      const Vector3d tip = corner - corner.z() / sun.z() * sun;
      if (scene.intersect(tip + 1e-6 * Vector3d::UnitZ(), sun, 0, (corner - tip).norm() * (1 - 1e-6))) continue;
      for (const auto& [id, image] : model.images) {
        const auto pixel = cam.project(image.cam_from_world * tip);
        if (!pixel || pixel->x() < 8 || pixel->y() < 8 || pixel->x() > cam.width() - 8 || pixel->y() > cam.height() - 8)
          continue;
        const Vector3d centre = camera_center(image.cam_from_world);
        const auto hit = scene.intersect(centre, (tip - centre).normalized());
        if (!hit || mesh.object_ids[hit->face] != 0 || std::abs(hit->distance - (tip - centre).norm()) > 1e-3) continue;
        pairs.push_back({{"view", image.name}, {"corner", {corner.x(), corner.y(), corner.z()}},
                         {"tip_pixel", {pixel->x(), pixel->y()}}});
      }
    }
  TextOutput out(path);
  out.stream() << nlohmann::json{{"up", {0, 0, 1}}, {"pairs", pairs}}.dump(2) << '\n';
  out.commit();
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-make-sample",
                   "Writes umbra's sample scene: OUT/mesh.obj, OUT/images/*.png, OUT/sparse/{cameras,images,points3D}.txt,\n"
                   "OUT/truth/viewN.albedo.tif (the albedo behind each photo; light: 0.35 + 0.65 δ·cosθ), OUT/sun.json (the\n"
                   "sun, toward -0.5 -0.7 0.6) and OUT/shadow-pairs.json (box corners and their shadow tips, for umbra-sun).");
  app.example("umbra-make-sample demo-out/scene");
  std::string out_dir;
  int width = 640, height = 480;
  app.add_option("OUT_DIR", out_dir, "folder to write the scene into")->required();
  app.add_option("--width", width, "photo width")->check(cli::Range(64, 8192));
  app.add_option("--height", height, "photo height")->check(cli::Range(64, 8192));
  return app.run(argc, argv, [&] {
    namespace fs = std::filesystem;
    fs::create_directories(fs::path(out_dir) / "images");
    fs::create_directories(fs::path(out_dir) / "sparse");
    fs::create_directories(fs::path(out_dir) / "truth");
    const mesh::TriangleMesh mesh = build_scene();
    write_obj(out_dir + "/mesh.obj", mesh);
    const raycast::Scene scene(mesh);

    const double f = 0.9 * width;
    const camera::Camera cam(camera::Model::OpenCV, width, height,
                             {f, f, width / 2.0, height / 2.0, -0.08, 0.02, 0.0005, -0.0003});
    io::ColmapModel model;
    model.cameras.emplace(1, io::ColmapCamera{1, cam});
    const Vector3d sun = Vector3d(-0.5, -0.7, 0.6).normalized();  // toward the sun
    const std::vector<Vector3d> eyes = {{-22, -20, 12}, {20, -22, 10}, {22, 18, 14}, {-18, 22, 11}};

    for (std::size_t i = 0; i < eyes.size(); ++i) {
      const auto image_id = std::uint32_t(i + 1);
      const Rigid3 cam_from_world = look_at(eyes[i], {0, 0, 2});
      const Rigid3 world_from_cam = cam_from_world.inverse();
      Image<std::uint8_t> photo(width, height, 3);
      Image<float> truth_albedo(width, height, 3, NAN);  // ground truth beside the photo: NaN on the sky
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
          Vector3d colour(0.55, 0.7, 0.9);  // sky
          if (const auto dir = cam.ray(camera::pixel_center(x, y))) {
            const Vector3d d = world_from_cam.rotation * *dir;
            if (const auto hit = scene.intersect(world_from_cam.translation, d)) {
              const Vector3d p = world_from_cam.translation + hit->distance * d;
              const Vector3d n = hit->geometric_normal;
              const double cos_sun = n.dot(sun);
              const bool lit = cos_sun > 0 && !scene.intersect(p + 1e-4 * n, sun);
              const Vector3d a = albedo(mesh.object_ids[hit->face], p, n);
              colour = a * (kAmbient + kDirect * (lit ? cos_sun : 0.0));
              for (int c = 0; c < 3; ++c) truth_albedo.at(x, y, c) = float(a[c]);
            }
          }
          for (int c = 0; c < 3; ++c) photo.at(x, y, c) = to_u8(colour[c]);
        }
      const std::string name = "view" + std::to_string(i + 1) + ".png";
      io::write_image(out_dir + "/images/" + name, photo);
      io::write_image(out_dir + "/truth/view" + std::to_string(i + 1) + ".albedo.tif", truth_albedo);
      model.images.emplace(image_id, io::ColmapImage{image_id, cam_from_world, 1, name, {}});
    }

    // 3D points: the boxes' corners and a grid on the ground; observed where visible, with a small known noise.
    std::vector<Vector3d> points;
    for (const auto& b : kBoxes)
      for (int c = 0; c < 8; ++c)
        points.emplace_back(c & 1 ? b.hi.x() : b.lo.x(), c & 2 ? b.hi.y() : b.lo.y(), c & 4 ? b.hi.z() : b.lo.z());
    for (int gx = -12; gx <= 12; gx += 3)
      for (int gy = -12; gy <= 12; gy += 3) points.emplace_back(gx, gy, 0);
    std::uint64_t next_id = 1;
    for (std::size_t k = 0; k < points.size(); ++k) {
      io::ColmapPoint3D point{next_id, points[k], {128, 128, 128}, 0, {}};
      double error_sum = 0;
      for (auto& [image_id, image] : model.images) {
        const auto pixel = cam.project(image.cam_from_world * points[k]);
        if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() > width || pixel->y() > height) continue;
        const Vector3d center = camera_center(image.cam_from_world);
        const Vector3d to_point = points[k] - center;
        const auto hit = scene.intersect(center, to_point.normalized());
        if (hit && hit->distance < to_point.norm() * (1 - 1e-4)) continue;  // hidden
        const double angle = 2.399963 * double(k * 7 + image_id);  // deterministic noise, golden angle steps
        const Eigen::Vector2d noise = 0.5 * std::fmod(0.618034 * double(k + image_id), 1.0) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        image.points2d.push_back({*pixel + noise, next_id});
        point.track.push_back({image_id, std::uint32_t(image.points2d.size() - 1)});
        error_sum += noise.norm();
      }
      if (point.track.size() < 2) {  // COLMAP keeps only points seen twice: drop the observations again
        for (const auto& t : point.track) model.images.at(t.image_id).points2d.pop_back();
        continue;
      }
      point.error = error_sum / double(point.track.size());
      model.points3d.emplace(next_id, point);
      ++next_id;
    }
    model.source = out_dir + "/sparse";
    io::check_consistency(model);
    io::write_colmap_text(model, out_dir + "/sparse");
    write_sun_file(out_dir + "/sun.json", sun);
    write_shadow_pairs(out_dir + "/shadow-pairs.json", scene, mesh, cam, model, sun);
    log("wrote " + std::to_string(model.images.size()) + " photos, " + std::to_string(model.points3d.size()) +
        " points and " + std::to_string(mesh.num_faces()) + " faces to " + out_dir);
  });
}
