#pragma once
// The pairs file of umbra-sun --from-shadows: corners of the scene and the tips of their shadows, each given in
// the frame, as a pixel of a view (through the view's ray onto the mesh) or as pixels of two or more views
// (triangulated: a post, or ground the mesh lacks). Read with every error naming the pair and the field.
//   {"up": [x, y, z]?, "pairs": [{"view"?, "corner" | "corner_pixel" | "corner_pixels", "tip_pixel" | "tip_pixels"}]}
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geo/frame.hpp"
#include "io/views.hpp"
#include "raycast/scene.hpp"
#include "shadow/sun_from_shadows.hpp"

namespace umbra::shadow {

struct PairsFile {
  std::vector<ShadowPair> pairs;
  std::optional<Eigen::Vector3d> up;  // the file's "up", if any
  nlohmann::json used;                // per pair: its view, corner and tip in 3D, triangulation residuals
};

PairsFile read_shadow_pairs(const std::string& path, const std::vector<io::View>& views, const raycast::Scene& scene,
                            const std::optional<geo::Frame>& frame);

// The sun from the pairs (estimate_sun), with its elevation above the file's up, else the frame's, else +z, and
// the pairs as used: the report of umbra-sun --from-shadows.
nlohmann::json sun_from_shadow_pairs(const PairsFile& file, const std::optional<geo::Frame>& frame);

}  // namespace umbra::shadow
