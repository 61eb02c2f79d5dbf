#pragma once
// A small test town: a ground square with three boxes on it (every motion of a model moves some surface), and
// cameras that look at it.
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "core/rigid.hpp"
#include "io/colmap_model.hpp"
#include "mesh/box.hpp"
#include "mesh/mesh.hpp"
#include "io/views.hpp"
#include "raycast/item_buffer.hpp"
#include "raycast/scene.hpp"
#include "sensor/view_sensor.hpp"

namespace umbra::testing {

using mesh::add_box;

// Ground plane z = 0 with three boxes standing on it: every direction of a motion moves some surface.
inline mesh::TriangleMesh town() {
  mesh::TriangleMesh m;
  m.vertices = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  add_box(m, {-3, -2, 0}, {-1, 1, 3});
  add_box(m, {1, -1, 0}, {2.5, 2, 2});
  add_box(m, {-1, 3, 0}, {3, 4, 1.5});
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
  return m;
}

inline mesh::TriangleMesh ground_only() {
  mesh::TriangleMesh m;
  m.vertices = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  m.object_ids = {0, 0};
  m.source_faces = {0, 1};
  return m;
}

inline Rigid3 look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_cam;
  world_from_cam << x, y, z;
  const Eigen::Matrix3d r = world_from_cam.transpose();
  return {Eigen::Quaterniond(r), -(r * eye)};
}

// A COLMAP model of surface points seen by cameras that share one camera: each point is observed (keypoint =
// exact projection plus Gaussian noise of noise_px) by every camera that images it unoccluded; points seen by
// fewer than two cameras are left out.
inline io::ColmapModel observed_model(const raycast::Scene& scene, const camera::Camera& camera,
                                      const std::vector<Rigid3>& poses, const std::vector<Eigen::Vector3d>& points,
                                      double noise_px = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, noise_px > 0 ? noise_px : 1);
  io::ColmapModel model;
  model.source = "test model";
  model.cameras.emplace(1, io::ColmapCamera{1, camera});
  for (std::size_t c = 0; c < poses.size(); ++c) {
    const auto id = std::uint32_t(c + 1);
    model.images[id] = {id, poses[c], 1, "v" + std::to_string(c), {}};
  }
  std::uint64_t next = 1;
  for (const auto& x : points) {
    io::ColmapPoint3D p;
    p.id = next;
    p.xyz = x;
    std::vector<std::pair<std::uint32_t, Eigen::Vector2d>> seen;
    for (auto& [id, image] : model.images) {
      const auto px = camera.project(image.cam_from_world * x);
      if (!px || px->x() < 0 || px->y() < 0 || px->x() > camera.width() || px->y() > camera.height()) continue;
      const Eigen::Vector3d centre = camera_center(image.cam_from_world);
      const auto hit = scene.intersect(centre, (x - centre).normalized());
      if (!hit || std::abs(hit->distance - (x - centre).norm()) > 1e-6 * (1 + (x - centre).norm())) continue;
      Eigen::Vector2d keypoint = *px;
      if (noise_px > 0) keypoint += Eigen::Vector2d(gauss(rng), gauss(rng));
      seen.emplace_back(id, keypoint);
    }
    if (seen.size() < 2) continue;
    for (const auto& [id, keypoint] : seen) {
      auto& image = model.images.at(id);
      p.track.push_back({id, std::uint32_t(image.points2d.size())});
      image.points2d.push_back({keypoint, next});
    }
    model.points3d[next++] = p;
  }
  return model;
}

// Lambertian shading of each face under a fixed light: every face boundary is an edge of the photo.
inline Image<float> shaded_photo(const mesh::TriangleMesh& mesh, const io::View& view) {
  const raycast::Scene scene(mesh);
  const auto buffer = raycast::render_item_buffer(scene, *sensor::make_sensor(view, std::nullopt));
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  Image<float> photo(buffer.ids.width, buffer.ids.height, 1, 0.05f);
  for (std::size_t i = 0; i < photo.pixels.size(); ++i) {
    const auto id = buffer.ids.pixels[i];
    if (id == 0) continue;
    const auto& f = mesh.faces[id - 1];
    const Eigen::Vector3d n =
        (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).normalized();
    photo.pixels[i] = float(0.2 + 0.7 * std::abs(n.dot(light)));
  }
  return photo;
}

// A far, narrow pinhole looking at the town, as satellites see a scene: a translation moves the image alike.
inline io::View pinhole_view(const std::string& name, const Eigen::Vector3d& eye) {
  io::View v;
  v.name = name;
  v.image = name;
  v.camera = camera::Camera(camera::Model::Pinhole, 640, 480, {6000, 6000, 320, 240});
  v.cam_from_world = look_at(eye, {0, 1, 1});
  return v;
}

}  // namespace umbra::testing
