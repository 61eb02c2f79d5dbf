#include "geo/up_estimate.hpp"

#include <Eigen/Eigenvalues>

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

UpFromWalls up_from_walls(const mesh::TriangleMesh& mesh, const Eigen::Vector3d& initial, double max_tilt_deg) {
  double total_area = 0;
  for (std::size_t f = 0; f < mesh.num_faces(); ++f) total_area += mesh.face_area(f);
  if (!(total_area > 0)) throw Error("up from walls: the mesh has no area");
  const double max_sin = std::sin(max_tilt_deg * M_PI / 180);
  Eigen::Vector3d up = initial.normalized();
  for (int iteration = 1; iteration <= 20; ++iteration) {
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    double area = 0;
    for (std::size_t f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3d n = mesh.face_normal(f);
      if (!n.allFinite() || std::abs(n.dot(up)) > max_sin) continue;
      const double a = mesh.face_area(f);
      scatter += a * n * n.transpose();
      area += a;
    }
    if (!(area > 0)) throw Error("up from walls: no face within " + std::to_string(max_tilt_deg) + " degrees of vertical");
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    Eigen::Vector3d next = eig.eigenvectors().col(0);
    if (next.dot(initial) < 0) next = -next;
    const double moved = std::atan2(next.cross(up).norm(), next.dot(up));
    up = next;
    if (moved < 1e-6)
      return {up, area / total_area, std::asin(std::sqrt(std::max(0.0, eig.eigenvalues()(0) / area))) * 180 / M_PI,
              eig.eigenvalues()(1) / area, iteration};
  }
  throw Error("up from walls: no convergence in 20 iterations");
}

}  // namespace umbra::geo
