#pragma once
// The walls of a building as a light meter: sunlit walls against shaded ones of the same object, which share a
// material. They pin the white level where the ground's shadows say little (white_level.hpp), and give the
// ambient term where the ground has no shadow at all.
#include <cstdint>
#include <vector>

#include "light/light.hpp"

namespace umbra::light {

// The walls of one object in one image, sunlit against shaded (attached or cast shadow). A building's walls share a
// material, and a shaded wall gets much of its light from the sunlit ground: their albedos in sun and in shade
// agree only under the right white level. Per pixel (an even sample of each side): the image's value, V, δ·cosθ
// and each bounce's share ([order · channels + channel]) at the white level the terms were made at.
struct WallPixel {
  std::vector<float> value, sky_orders, sun_orders;
  float visibility = 1, cos = 0;
};
struct WallPair {
  std::uint32_t object = 0;
  std::vector<WallPixel> sun, shade;
};

// The wall pairs of one image: faces within `vertical_deg` of vertical, clean pixels (`options.boundary_gap`
// around them on the same face and in the same light), unsaturated, sunlit ones with δ·cosθ >= 0.1; at least
// max(options.min_pixels, 20) a side, at most `most` kept. `terms` may be null (the paper's model: V = 1, no
// bounce) or without the bounce orders (no bounce).
std::vector<WallPair> wall_pairs(const Image<float>& image, const mesh::TriangleMesh& mesh, const shadow::ShadowBuffer& shadow,
                                 const Eigen::Vector3d& up, const FitOptions& options, const PixelTerms* terms,
                                 double vertical_deg = 10, std::size_t most = 256);

// log(median albedo in shade / median albedo in sun) of one wall pair, channel c, under (a, b), each bounce k + 1
// times q^(k+1) (q: the white level the orders were made at over the one tried; 1 for the orders as made). The
// albedo of one material agrees in sun and in shade: 0 under the right light. 1 where a side has no light.
double wall_log_ratio(const WallPair& wall, std::size_t c, double a, double b, double q = 1);

// The light from the walls alone, where no near-horizontal surface has a shadow (a facade photographed from the
// street): per channel, the a whose wall pairs' log ratios are smallest (Cauchy loss at their robust sigma; an
// even grid over [0, 1), then bounded golden-section steps), b = (1 - a) / cosθ1, the shady model u = 0, v = a.
// Throws umbra::Error on a grazing sun, with fewer than kLeastWallPairs pairs, or where they scatter by more than
// `most_scatter` in log at the best a (kMostWallScatter; a first fit before the bounced light is known may allow
// more).
constexpr std::size_t kLeastWallPairs = 3;
constexpr double kMostWallScatter = 0.2;
LightModel fit_light_from_walls(const std::vector<WallPair>& walls, double cos_theta1, double most_scatter = kMostWallScatter);

}  // namespace umbra::light
