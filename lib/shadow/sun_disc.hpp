#pragma once
// The sun as a disc rather than a point: δ in [0, 1], the share of the disc a surface point sees, so that shadows
// have a penumbra (an occluder h away softens its edge over about h·0.0093 for the real sun's 0.53°: 9 cm behind
// a 10 m wall, 1.3 m behind Giza's 140 m pyramid, 2.6 of its 0.5 m pixels).
#include <Eigen/Core>
#include <cstddef>

#include "raycast/scene.hpp"

namespace umbra::shadow {

// The real sun's angular diameter (it varies by 3% over the year): umbra-fit-light's default, carried by the
// light file into umbra-albedo and umbra-render.
constexpr double kRealSunDiameterDeg = 0.53;

struct SunDisc {
  double diameter_deg = 0;  // angular diameter; 0 is the paper's point sun (one ray, δ 0 or 1)
  int rays = 32;            // over the disc, where its centre and rim disagree
  bool is_point() const { return !(diameter_deg > 0); }
};

// Throws umbra::Error unless the diameter is in [0, 5] degrees and the rays in [4, 1024].
void check_sun_disc(const SunDisc& disc);

// The share of the disc seen from a surface point (normal on the side it is seen from, facing the sun), given
// whether the ray toward the disc's centre was blocked. The centre and four rim rays decide where they agree
// (δ 0 or 1: an occluder smaller than the disc that hides neither is missed); elsewhere `disc.rays` rays over the
// disc (a sunflower pattern: fixed, so that a render is the same on every run) give δ. Adds the rays cast to
// `rays_cast`.
double visible_share(const raycast::Scene& scene, const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                     const Eigen::Vector3d& toward_sun, double offset, const SunDisc& disc, bool centre_blocked,
                     std::size_t& rays_cast);

}  // namespace umbra::shadow
