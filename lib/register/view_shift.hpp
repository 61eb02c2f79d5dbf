#pragma once
// One view's part of a multi-view registration (register/multi_view.hpp): the search for its image shift
// (predicted shading against the photo, or the model's edges against the photo's gradient), the bounded
// sub-pixel refinement of an RPC view, and the check that decides whether the shift is applied: the model as
// the view shows it, scored against the photo before and after. Shared with multi_view.cpp only.
#include <memory>
#include <optional>
#include <vector>

#include "core/image.hpp"
#include "register/edge_alignment.hpp"
#include "register/multi_view.hpp"
#include "raycast/scene.hpp"
#include "sensor/sensor.hpp"

namespace umbra::registration::detail {

struct SearchContext {
  const raycast::Scene& scene;
  const mesh::TriangleMesh& mesh;
  const std::vector<bool>& border_faces;  // mesh::faces_at_open_border: where a DSM ends or has a hole
  const std::optional<geo::Frame>& frame;
  const MultiViewOptions& options;
};

// s: the view's sensor; photo: grey, the view's size, with its gradient. `boundaries`: set to the model's
// boundary map of every kind as the search render shows it (for the residual renders' bands). The result's
// `applied` says whether the shift passed the checks (options.force applies it regardless).
ViewShift shift_of_view(const io::View& view, const sensor::Sensor& s, const Image<float>& photo,
                        const PhotoGradient& gradient, const SearchContext& context, Image<float>& boundaries);

// How well the model, seen through `s` (the model `scene` holds), matches the photo, by the view's search
// measure: the predicted shading's gradient correlation under `sun` (at the search's `smoothing`), or, without
// one, the oriented-edge score at no shift.
double match_score(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const std::vector<bool>& border_faces,
                   const sensor::Sensor& s, const Image<float>& photo, const PhotoGradient& gradient,
                   const std::optional<Eigen::Vector3d>& sun, const MultiViewOptions& options, int smoothing);

// Pixels within `reach` (a square) of an edge pixel of `edges` or of the image's border.
Image<std::uint8_t> near_edges(const Image<float>& edges, int reach);
// Edge pixels outside `kept` cleared.
void clear_outside(Image<float>& edges, const Image<std::uint8_t>& kept);
// The sensor of `view` moved to `image_shift`: an RPC sensor keeps its starting grid.
std::unique_ptr<sensor::Sensor> shifted_sensor(const sensor::Sensor& base, io::View view, const Eigen::Vector2d& image_shift,
                                               const std::optional<geo::Frame>& frame);
// Logged as a warning and kept in the view's record.
void warn(ViewShift& view, const std::string& message);

}  // namespace umbra::registration::detail
