#include "geo/up_estimate.hpp"

#include <cmath>

#include "core/error.hpp"

namespace umbra::geo {

UpFromCameras up_from_cameras(const std::vector<Rigid3>& cam_from_world) {
  if (cam_from_world.empty()) throw Error("up from cameras: no cameras");
  std::vector<Eigen::Vector3d> ups;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& c : cam_from_world) {
    // Image rows grow downward (y down), so the camera's -y axis, in the world, is its up.
    const Eigen::Vector3d up = -(c.rotation.conjugate() * Eigen::Vector3d::UnitY());
    ups.push_back(up);
    sum += up;
  }
  if (!(sum.norm() > 1e-9)) throw Error("up from cameras: the cameras' up directions cancel out");
  UpFromCameras out{sum.normalized(), 0};
  double s = 0;
  for (const auto& u : ups) s += std::pow(std::atan2(u.cross(out.up).norm(), u.dot(out.up)), 2);
  out.spread_deg = std::sqrt(s / double(ups.size())) * 180 / M_PI;
  return out;
}

UpFromGround up_from_ground(const mesh::TriangleMesh& mesh, const Eigen::Vector3d& initial, double max_tilt_deg) {
  Eigen::Vector3d up = initial.normalized();
  const double cos_tilt = std::cos(max_tilt_deg * M_PI / 180);
  double total_area = 0;
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) total_area += mesh.face_area(f);
  if (!(total_area > 0)) throw Error("up from ground: the mesh has no area");
  UpFromGround out{up, 0, 0};
  for (int iteration = 1; iteration <= 20; ++iteration) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double area = 0;
    for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
      Eigen::Vector3d n = mesh.face_normal(f);
      if (n.dot(up) < 0) n = -n;
      if (n.dot(up) < cos_tilt) continue;
      const double a = mesh.face_area(f);
      sum += a * n;
      area += a;
    }
    if (!(area > 0)) throw Error("up from ground: no face within " + std::to_string(max_tilt_deg) + " degrees of the first estimate");
    const Eigen::Vector3d next = sum.normalized();
    const double moved = std::atan2(next.cross(up).norm(), next.dot(up));
    up = next;
    out = {up, area / total_area, iteration};
    if (moved < 1e-6) return out;
  }
  throw Error("up from ground: no convergence in 20 iterations");
}

}  // namespace umbra::geo
