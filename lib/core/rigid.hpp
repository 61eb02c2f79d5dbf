#pragma once
// Rigid transforms in double, named target_from_source (COLMAP's convention: x_cam = R·x_world + t).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace umbra {

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return rotation * x + translation; }
  Rigid3 operator*(const Rigid3& other) const {
    return {rotation * other.rotation, rotation * other.translation + translation};
  }
  Rigid3 inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return {inv, -(inv * translation)};
  }
};

// Camera centre in the world from cam_from_world.
inline Eigen::Vector3d camera_center(const Rigid3& cam_from_world) { return cam_from_world.inverse().translation; }

// The ray caster works in float around this point so that large (UTM, ECEF) coordinates lose no precision.
struct LocalOrigin {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3f to_local(const Eigen::Vector3d& x) const { return (x - origin).cast<float>(); }
  Eigen::Vector3d to_world(const Eigen::Vector3f& x) const { return x.cast<double>() + origin; }
};

}  // namespace umbra
