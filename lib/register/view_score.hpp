#pragma once
// The paper's model/photo check for one view (umbra-itembuf --register): how the model's boundaries meet the
// photo's edges at small shifts, by the oriented-edge score (edge_alignment.hpp) or by correlating the photo's
// gradient magnitude with the model's soft edge strength over the model's footprint (registration.hpp).
#include <Eigen/Core>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/image.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "register/edges.hpp"

namespace umbra::registration {

enum class Score { Oriented, Ncc };

struct ViewScoreOptions {
  Score score = Score::Oriented;
  int radius = 6;  // largest shift tried, pixels
  // Which boundaries are scored: all, creases, outlines, creases-under, creases-other (these two need up).
  std::string kinds = "all";
  std::optional<Eigen::Vector3d> up;
  std::optional<std::array<int, 4>> box;  // score only boundaries in columns [x0, x1) and rows [y0, y1)
};

// The boundary options of `kinds` on top of `base` (crease angle, mesh ends). Throws UsageError when a kind
// needs up and none is given, Error on an unknown kind.
BoundaryOptions boundaries_of_kind(const BoundaryOptions& base, const std::string& kinds,
                                   const std::optional<Eigen::Vector3d>& up);

// The scored boundaries as a hard map (overlays draw it).
Image<float> scored_boundary_map(const raycast::ItemBuffer& buffer, const mesh::TriangleMesh& mesh,
                                 const BoundaryOptions& scored);

// The score at the camera's pose and the best shift (JSON: the tool's "registration" record). photo: grey, the
// buffer's size. base: all boundary kinds (the NCC score uses them all); scored: the kinds scored. The record
// says whether the best shift lies on the search window's edge (at_search_edge) and lists warnings; an NCC
// whose best correlation is not positive gives no shift (best_shift_px null).
nlohmann::json score_view(const raycast::ItemBuffer& buffer, const mesh::TriangleMesh& mesh, const Image<float>& photo,
                          const BoundaryOptions& base, const BoundaryOptions& scored, const ViewScoreOptions& options);

// The same record for edges the caller predicted (register/predicted_edges.hpp: the model's shading under the
// sun and its outlines) instead of the buffer's geometric boundaries; options.kinds does not apply.
nlohmann::json score_view_on_edges(const raycast::ItemBuffer& buffer, const Image<float>& photo, const Image<float>& edges,
                                   const ViewScoreOptions& options);

}  // namespace umbra::registration
