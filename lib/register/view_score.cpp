#include "register/view_score.hpp"

#include "core/error.hpp"
#include "register/edge_alignment.hpp"
#include "register/registration.hpp"

namespace umbra::registration {

BoundaryOptions boundaries_of_kind(const BoundaryOptions& base, const std::string& kinds,
                                   const std::optional<Eigen::Vector3d>& up) {
  BoundaryOptions scored = base;
  if (kinds == "all") return scored;
  if (kinds == "outlines") {
    scored.creases = false;
    return scored;
  }
  if (kinds != "creases" && kinds != "creases-under" && kinds != "creases-other")
    throw Error("boundaries: expected all, creases, outlines, creases-under or creases-other, got '" + kinds + "'");
  scored.silhouettes = scored.object_changes = false;
  if (kinds == "creases") return scored;
  if (!up) throw UsageError("--boundaries " + kinds + " needs --up");
  scored.up = *up;
  scored.crease_side = kinds == "creases-under" ? BoundaryOptions::CreaseSide::NextToUnderside
                                                : BoundaryOptions::CreaseSide::AwayFromUnderside;
  return scored;
}

Image<float> scored_boundary_map(const raycast::ItemBuffer& buffer, const mesh::TriangleMesh& mesh,
                                 const BoundaryOptions& scored) {
  return model_boundaries(model_edge_strength(buffer.ids, buffer.depth, mesh, scored));
}

namespace {

// The search's verdict beside its shift: whether it lies on the window's edge, and the warnings.
nlohmann::json with_search_verdict(nlohmann::json j, double dx, double dy, int radius) {
  const auto edge = search_edge_warning(dx, dy, radius);
  j["at_search_edge"] = edge.has_value();
  j["warnings"] = nlohmann::json::array();
  if (edge) j["warnings"].push_back(*edge);
  return j;
}

nlohmann::json oriented_score(const Image<float>& photo, Image<float> boundaries, const ViewScoreOptions& options,
                              const std::string& edges_scored) {
  if (const auto& b = options.box)
    for (int y = 0; y < boundaries.height; ++y)
      for (int x = 0; x < boundaries.width; ++x)
        if (x < (*b)[0] || y < (*b)[1] || x >= (*b)[2] || y >= (*b)[3]) boundaries.at(x, y) = 0;
  const auto r = align_edges(photo, boundaries, options.radius);
  return with_search_verdict(
      {{"score", "oriented"}, {"score_at_zero", r.score_at_zero}, {"best_shift_px", {r.best_dx, r.best_dy}},
       {"sigma_px", {r.sigma_dx, r.sigma_dy}}, {"best_score", r.best_score}, {"peak_ratio", r.peak_ratio},
       {"edge_pixels", r.edge_pixels}, {"boundaries", edges_scored}, {"search_radius_px", r.search_radius}},
      r.best_dx, r.best_dy, options.radius);
}

nlohmann::json ncc_score(const raycast::ItemBuffer& buffer, const Image<float>& photo, const Image<float>& strength,
                         int radius) {
  Image<float> footprint(buffer.ids.width, buffer.ids.height, 1, 0.f);
  for (std::size_t i = 0; i < footprint.pixels.size(); ++i) footprint.pixels[i] = buffer.ids.pixels[i] != 0;
  footprint = blur(footprint, 3);
  const auto r = register_edges(gradient_magnitude(blur(photo)), blur(strength), footprint, radius);
  nlohmann::json j = {{"score", "ncc"}, {"score_at_zero", r.score_at_zero}, {"best_shift_px", {r.best_dx, r.best_dy}},
                      {"best_score", r.best_score}, {"search_radius_px", r.search_radius}};
  if (r.best_score > 0) return with_search_verdict(j, r.best_dx, r.best_dy, radius);
  // A correlation that is not positive at its best matches nothing: no shift, rather than the least bad one.
  j["best_shift_px"] = nullptr;
  j["at_search_edge"] = false;
  j["warnings"] = {"the best correlation is " + std::to_string(r.best_score) +
                   " (not positive): the model's edges match nothing in the image, and no shift is reported"};
  return j;
}

void check_size(const raycast::ItemBuffer& buffer, const Image<float>& photo) {
  if (photo.width != buffer.ids.width || photo.height != buffer.ids.height)
    throw Error("image is " + std::to_string(photo.width) + "x" + std::to_string(photo.height) + " but its camera is " +
                std::to_string(buffer.ids.width) + "x" + std::to_string(buffer.ids.height));
}

}  // namespace

nlohmann::json score_view(const raycast::ItemBuffer& buffer, const mesh::TriangleMesh& mesh, const Image<float>& photo,
                          const BoundaryOptions& base, const BoundaryOptions& scored, const ViewScoreOptions& options) {
  check_size(buffer, photo);
  nlohmann::json j = options.score == Score::Ncc
                         ? ncc_score(buffer, photo, model_edge_strength(buffer.ids, buffer.depth, mesh, base), options.radius)
                         : oriented_score(photo, scored_boundary_map(buffer, mesh, scored), options, options.kinds);
  j["edge_model"] = "geometric";
  return j;
}

nlohmann::json score_view_on_edges(const raycast::ItemBuffer& buffer, const Image<float>& photo, const Image<float>& edges,
                                   const ViewScoreOptions& options) {
  check_size(buffer, photo);
  if (edges.width != photo.width || edges.height != photo.height) throw Error("predicted edges: not the image's size");
  nlohmann::json j = options.score == Score::Ncc ? ncc_score(buffer, photo, edges, options.radius)
                                                 : oriented_score(photo, edges, options, "predicted");
  j["edge_model"] = "shading";
  return j;
}

}  // namespace umbra::registration
