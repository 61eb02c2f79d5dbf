#include "plan/acquisition.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <cstdio>

#include "core/error.hpp"

namespace umbra::plan {

Rigid3 look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 0) || !forward.allFinite() || !up.allFinite())
    throw Error("plan: the camera and its target must be distinct finite points");
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d right = z.cross(up.normalized());
  if (right.norm() < 1e-9) throw Error("plan: the camera looks along the up direction; give another up");
  const Eigen::Vector3d x = right.normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);          // image down
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  return {Eigen::Quaterniond(r).normalized(), -(r * eye)};
}

io::View virtual_view(const std::string& name, const camera::Camera& camera, const Rigid3& cam_from_world) {
  io::View v;
  v.name = name;
  v.camera = camera;
  v.cam_from_world = cam_from_world;
  return v;
}

namespace {

// The camera with its principal point moved so that `point_in_cam` images at the centre column.
camera::Camera centred_on(const camera::Camera& camera, const Eigen::Vector3d& point_in_cam) {
  std::vector<std::string> names;  // COLMAP's order: "f, cx, cy, k" ...
  std::istringstream order(camera.info().params_info);
  for (std::string name; std::getline(order, name, ',');) names.push_back(name.substr(name.find_first_not_of(' ')));
  const auto cx = std::find(names.begin(), names.end(), "cx");
  if (cx == names.end())
    throw Error(std::string("plan: a centred pair needs a camera model with a principal point (cx); ") + camera.info().name +
                " has none");
  const auto pixel = camera.project(point_in_cam);
  if (!pixel) throw Error("plan: the target is not in front of the camera");
  std::vector<double> params = camera.params();
  params[std::size_t(cx - names.begin())] += 0.5 * camera.width() - pixel->x();
  return camera::Camera(camera.model(), camera.width(), camera.height(), params);
}

}  // namespace

std::vector<io::View> stereo_pair(const std::string& name, const camera::Camera& camera, const StereoPair& p) {
  if (!(p.distance > 0) || !(p.base_to_height > 0)) throw Error("plan: the distance and base-to-height ratio must be positive");
  const Eigen::Vector3d up = p.up.normalized();
  Eigen::Vector3d base = p.base_direction - p.base_direction.dot(up) * up;
  if (base.norm() < 1e-9) throw Error("plan: the base direction is vertical");
  base.normalize();
  const Eigen::Vector3d middle = p.target + p.distance * up;
  const double half = 0.5 * p.base_to_height * p.distance;
  std::vector<io::View> out;
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector3d eye = middle + side * half * base;
    // Parallel axes: both look straight down (toward -up), image right along the base: rows are epipolar lines.
    // (looking along -up, an image up of up × base puts the image's right along the base).
    const Rigid3 pose = p.converged ? look_at(eye, p.target, up) : look_at(eye, eye - up, up.cross(base));
    const bool shift = p.centred && !p.converged;
    out.push_back(virtual_view(name + (side < 0 ? "-left" : "-right"), shift ? centred_on(camera, pose * p.target) : camera, pose));
  }
  return out;
}

namespace {

Eigen::Vector3d catmull_rom(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& p3, double t) {
  return 0.5 * (2 * p1 + t * (p2 - p0 + t * (2 * p0 - 5 * p1 + 4 * p2 - p3 + t * (3 * (p1 - p2) + p3 - p0))));
}

}  // namespace

std::vector<io::View> camera_path(const std::string& name, const camera::Camera& camera, const std::vector<KeyFrame>& keys,
                                  const Eigen::Vector3d& up, int frames) {
  if (keys.size() < 2) throw Error("plan: a camera path needs at least 2 key frames");
  if (frames < 2 || frames > 1000000) throw Error("plan: a camera path needs 2 to 1000000 frames");
  std::vector<Eigen::Quaterniond> rotations;
  for (const auto& k : keys) rotations.push_back(look_at(k.eye, k.target, up).rotation);
  const int n = int(keys.size());
  auto key = [&](int i) { return keys[std::size_t(std::clamp(i, 0, n - 1))].eye; };
  std::vector<io::View> out;
  for (int f = 0; f < frames; ++f) {
    const double s = double(f) * (n - 1) / (frames - 1);
    const int i = std::min(int(s), n - 2);
    const double t = s - i;
    const Eigen::Vector3d eye = catmull_rom(key(i - 1), key(i), key(i + 1), key(i + 2), t);
    Eigen::Quaterniond a = rotations[std::size_t(i)], b = rotations[std::size_t(i) + 1];
    if (a.dot(b) < 0) b.coeffs() = -b.coeffs();
    const Eigen::Quaterniond q = a.slerp(t, b).normalized();
    char label[32];
    std::snprintf(label, sizeof label, "-%04d", f);
    out.push_back(virtual_view(name + label, camera, Rigid3{q, -(q * eye)}));
  }
  return out;
}

std::vector<io::View> along_track_pair(const std::string& name, const std::string& sensor_path,
                                       const nlohmann::json& platform, const std::string& platform_where, int lines,
                                       double pitch_deg, const Eigen::Vector3d& target) {
  if (!platform.is_object()) throw Error(platform_where + ": expected a platform object");
  if (platform.contains("pointing") && platform["pointing"].contains("pitch_deg"))
    throw Error(platform_where + ": pointing.pitch_deg is set; the pair sets the pitch itself");
  std::vector<io::View> out;
  for (const double sign : {1.0, -1.0}) {
    nlohmann::json p = platform;
    p["pointing"]["pitch_deg"] = sign * pitch_deg;
    const nlohmann::json camera = {{"model", "SENSOR"}, {"sensor", sensor_path}, {"platform", p}, {"lines", lines},
                                   {"centre_on", {target.x(), target.y(), target.z()}}};
    out.push_back(io::view_from_json({{"name", name + (sign > 0 ? "-forward" : "-backward")}, {"image", ""},
                                      {"camera", camera}},
                                     platform_where));
  }
  return out;
}

}  // namespace umbra::plan
