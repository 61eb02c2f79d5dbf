#pragma once
// Where a ray crosses an ellipsoidal height (a level of an RPC's or a fit's 3D grid).
#include <optional>

#include "geo/frame.hpp"
#include "sensor/sensor.hpp"

namespace umbra::sensor {

// The point of `ray` (scene frame) at height h above WGS84: secant on the range, at most 60 steps to 1e-6 m;
// nothing when it does not converge (a ray parallel to the level).
std::optional<Eigen::Vector3d> point_at_height(const WorldRay& ray, const geo::Frame& frame, double h);

}  // namespace umbra::sensor
