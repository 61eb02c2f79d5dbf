#include "speed_scenes.hpp"

#include <cmath>
#include <filesystem>

#include "mesh/box.hpp"
#include "core/error.hpp"
#include "io/views.hpp"

namespace umbra::bench {

namespace {


PinholePose looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up, int w,
                       int h, double f) {
  const Eigen::Vector3d z = (target - eye).normalized(), x = z.cross(up).normalized(), y = z.cross(x);
  Eigen::Matrix3d r;
  r << x.transpose(), y.transpose(), z.transpose();
  return {w, h, f, r, eye};
}

void finish_mesh(mesh::TriangleMesh& m) {
  m.object_ids.assign(m.faces.size(), 0);
  m.source_faces.resize(m.faces.size());
  for (std::size_t i = 0; i < m.faces.size(); ++i) m.source_faces[i] = std::uint32_t(i);
}

}  // namespace

SpeedScene generated_scene(const std::string& name, int n, int boxes, int frames) {
  SpeedScene s;
  s.name = name;
  mesh::TriangleMesh& m = s.mesh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.vertices.emplace_back(-20 + 40.0 * i / n, -20 + 40.0 * j / n, 0.05 * std::sin(i * 40.0 / n) * std::cos(j * 13.0 / n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + std::uint32_t(n) + 1, d = c + 1;
      m.faces.push_back({a, b, d});
      m.faces.push_back({a, d, c});
    }
  const int side = int(std::ceil(std::sqrt(double(boxes))));
  for (int k = 0; k < boxes; ++k) {
    const double x = -14.0 + 28.0 * (k % side) / std::max(side - 1, 1), y = -14.0 + 28.0 * (k / side) / std::max(side - 1, 1);
    mesh::add_box(m, {x, y, 0}, {x + 3.0, y + 2.0, 1.0 + k % 4});
  }
  finish_mesh(m);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ(), centre = Eigen::Vector3d::Zero();
  for (const auto& eye : {Eigen::Vector3d(-25, -25, 15), Eigen::Vector3d(25, -22, 14), Eigen::Vector3d(22, 26, 16),
                          Eigen::Vector3d(-24, 23, 13)})
    s.photos.push_back(looking_at(eye, centre, up, 1280, 960, 1100));
  for (int i = 0; i < std::max(frames, 1); ++i) {
    const double angle = -M_PI / 2 + 2 * M_PI * i / std::max(frames, 1);
    s.targets.push_back(looking_at({30 * std::cos(angle), 30 * std::sin(angle), 12}, centre, up, 1000, 1000, 900));
  }
  s.toward_sun = Eigen::Vector3d(0.4, -0.3, 0.8).normalized();
  return s;
}

SpeedScene real_scene(const std::string& mesh_path, const std::string& views_path, int frames) {
  SpeedScene s;
  s.name = std::filesystem::path(mesh_path).stem().string();
  s.mesh = mesh::read_mesh(mesh_path);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const auto& v : io::read_views(views_path)) {
    if (!v.camera) continue;
    const Eigen::Matrix3d r = v.cam_from_world.rotation.toRotationMatrix();
    const Eigen::Vector3d centre = -(r.transpose() * v.cam_from_world.translation);
    s.photos.push_back({v.width(), v.height(), v.camera->params()[0], r, centre});
    up += r.transpose() * Eigen::Vector3d(0, -1, 0);  // photos are taken upright: image up is the scene's up
  }
  if (s.photos.empty()) fail(views_path, "", "the speed benchmark needs central cameras");
  up.normalize();
  const PinholePose& first = s.photos.front();
  const double scale = 1000.0 / first.width;
  for (int i = 0; i < std::max(frames, 1); ++i) {
    // The path: the first photo's pose turned about the up axis, a degree a frame.
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 180 * i, up).toRotationMatrix();
    s.targets.push_back({1000, int(std::lround(first.height * scale)), first.f * scale, first.cam_from_world * turn,
                         first.centre});
  }
  const Eigen::Vector3d across = up.unitOrthogonal();
  s.toward_sun = (up + 0.6 * across).normalized();
  return s;
}

std::unique_ptr<sensor::Sensor> umbra_sensor(const PinholePose& p) {
  const camera::Camera camera(camera::Model::Pinhole, p.width, p.height, {p.f, p.f, p.width / 2.0, p.height / 2.0});
  return std::make_unique<sensor::CentralSensor>(
      camera, Rigid3{Eigen::Quaterniond(p.cam_from_world), -(p.cam_from_world * p.centre)});
}

reference::Pinhole reference_camera(const PinholePose& p, const LocalOrigin& origin) {
  reference::Pinhole c;
  c.width = p.width;
  c.height = p.height;
  c.fx = c.fy = float(p.f);
  c.cx = float(p.width / 2.0);
  c.cy = float(p.height / 2.0);
  c.cam_from_world = p.cam_from_world.cast<float>();
  c.centre = origin.to_local(p.centre);
  return c;
}

}  // namespace umbra::bench
