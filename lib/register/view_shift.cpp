#include "register/view_shift.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "raycast/item_buffer.hpp"
#include "register/edges.hpp"
#include "register/predicted_edges.hpp"
#include "register/shading_alignment.hpp"
#include "sensor/view_sensor.hpp"
#include "shadow/shadow_buffer.hpp"

namespace umbra::registration::detail {

Image<std::uint8_t> near_edges(const Image<float>& edges, int reach) {
  const int w = edges.width, h = edges.height;
  Image<std::uint8_t> along_rows(w, h, 1, 0), out(w, h, 1, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0, last = -reach - 1; x < w; ++x) {
      if (edges.at(x, y) > 0) last = x;
      if (x - last <= reach) along_rows.at(x, y) = 1;
    }
    for (int x = w - 1, last = w + reach; x >= 0; --x) {
      if (edges.at(x, y) > 0) last = x;
      if (last - x <= reach) along_rows.at(x, y) = 1;
    }
  }
  for (int x = 0; x < w; ++x) {
    for (int y = 0, last = -reach - 1; y < h; ++y) {
      if (along_rows.at(x, y)) last = y;
      if (y - last <= reach) out.at(x, y) = 1;
    }
    for (int y = h - 1, last = h + reach; y >= 0; --y) {
      if (along_rows.at(x, y)) last = y;
      if (last - y <= reach) out.at(x, y) = 1;
    }
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (x < reach || y < reach || x >= w - reach || y >= h - reach) out.at(x, y) = 1;
  return out;
}

void clear_outside(Image<float>& edges, const Image<std::uint8_t>& kept) {
  for (std::size_t i = 0; i < edges.pixels.size(); ++i)
    if (!kept.pixels[i]) edges.pixels[i] = 0;
}

std::unique_ptr<sensor::Sensor> shifted_sensor(const sensor::Sensor& base, io::View view, const Eigen::Vector2d& image_shift,
                                               const std::optional<geo::Frame>& frame) {
  if (const auto* rpc = dynamic_cast<const sensor::RpcSensor*>(&base)) return rpc->with_image_shift(image_shift);
  view.rpc_image_shift = image_shift;
  return sensor::make_sensor(view, frame);
}

void warn(ViewShift& view, const std::string& message) {
  log("warning: " + view.name + ": " + message);
  view.warnings.push_back(message);
}

namespace {

// Pixels that see a face at the mesh's open border: a DSM's outline and the rims of its holes, where a stereo
// DSM is at its worst and a step to nothing is no edge of the scene.
Image<std::uint8_t> open_border_pixels(const Image<std::uint32_t>& ids, const std::vector<bool>& border_faces) {
  Image<std::uint8_t> out(ids.width, ids.height, 1, 0);
  for (std::size_t i = 0; i < ids.pixels.size(); ++i) {
    const std::uint32_t id = ids.pixels[i];
    out.pixels[i] = id > 0 && id - 1 < border_faces.size() && border_faces[id - 1];
  }
  return out;
}

// The model's boundaries with the mesh's open border left out (umbra-itembuf counts it only on request).
BoundaryOptions without_mesh_ends(const SearchContext& c) {
  BoundaryOptions kinds;
  kinds.crease_deg = c.options.crease_deg;
  kinds.border_faces = &c.border_faces;
  kinds.mesh_ends = false;
  return kinds;
}

// What one render of the model through a sensor gives the search: its item buffer, its edges (geometric, or
// the predicted shading's and the outlines), and under a sun the predicted shading itself.
struct ModelView {
  raycast::ItemBuffer buffer;
  Image<float> edges, shading;
  Image<std::uint8_t> open_border;
};
ModelView model_view(const SearchContext& c, const sensor::Sensor& s, const std::optional<Eigen::Vector3d>& sun) {
  ModelView out;
  if (!sun) {
    out.buffer = raycast::render_item_buffer(c.scene, s);
    out.edges = model_boundaries(model_edge_strength(out.buffer.ids, out.buffer.depth, c.mesh, without_mesh_ends(c)));
  } else {
    const shadow::ShadowBuffer shadows = shadow::render_shadow_buffer(c.scene, s, *sun);
    PredictedEdges predicted = predicted_edges(c.mesh, shadows);
    out.buffer = shadow::item_buffer_of(shadows);
    out.edges = std::move(predicted.boundaries);
    out.shading = std::move(predicted.shading);
  }
  out.open_border = open_border_pixels(out.buffer.ids, c.border_faces);
  if (!sun) return out;
  // Predicted shading edges on the open border are where the DSM stops, not where the scene's light changes.
  for (std::size_t i = 0; i < out.edges.pixels.size(); ++i)
    if (out.open_border.pixels[i]) out.edges.pixels[i] = 0;
  return out;
}

// The search's answer in one form for both measures.
struct Found {
  Eigen::Vector2d shift{0, 0}, sigma{0, 0};
  double peak_ratio = 0, at_zero = 0, best = 0;
  bool at_window_edge = false;
  double peak_z = 0;  // the shading search's distinctness (shading_alignment.hpp); the edges' have none
  int smoothing = 0;  // the shading search's smoothing (box half-width, px)
};
Found search(const ModelView& m, const Image<float>& photo, const PhotoGradient& gradient, bool shading, int radius,
             std::optional<int> smoothing = std::nullopt) {
  Found f;
  if (shading) {
    const ShadingAlignment a = align_shading(photo, m.shading, radius, &m.open_border, smoothing);
    f = {{a.best_dx, a.best_dy}, {a.sigma_dx, a.sigma_dy}, a.peak_ratio, a.score_at_zero, a.best_score, a.at_window_edge};
    f.peak_z = a.peak_z;
    f.smoothing = a.smoothing;
  } else {
    const EdgeAlignment a = align_edges(gradient, m.edges, radius);
    f = {{a.best_dx, a.best_dy}, {a.sigma_dx, a.sigma_dy}, a.peak_ratio, a.score_at_zero, a.best_score,
         std::max(std::abs(a.best_dx), std::abs(a.best_dy)) >= radius - 0.5};
  }
  return f;
}

// An RPC view takes a sub-pixel shift: re-render at the estimate and search a small window around it until the
// update is small. A sub-pixel refinement that wants to move far has lost the peak (a stereo DSM's noise, a
// second optimum): a step over max_refinement_step_px, or a total over max_refinement_total_px from the
// search's answer, stops it at the last good estimate with a warning.
void refine(const io::View& view, const sensor::Sensor& base, const Image<float>& photo, const PhotoGradient& gradient,
            const SearchContext& c, const std::optional<Eigen::Vector3d>& sun, bool shading, Found& found, ViewShift& out) {
  const MultiViewOptions& o = c.options;
  const Eigen::Vector2d searched = found.shift;
  const int window = shading ? 2 : 3;
  for (; out.refinements < o.max_refinements; ++out.refinements) {
    const auto sensor = shifted_sensor(base, view, view.rpc_image_shift + found.shift, c.frame);
    const Found local = search(model_view(c, *sensor, sun), photo, gradient, shading, window, found.smoothing);
    out.last_refinement_px = local.shift.norm();
    if (out.last_refinement_px > o.max_refinement_step_px || (found.shift + local.shift - searched).norm() > o.max_refinement_total_px) {
      out.refinement_bounded = true;
      warn(out, "the shift refinement wanted to move " + shown(out.last_refinement_px) + " px from (" +
                    shown(found.shift.x()) + ", " + shown(found.shift.y()) + "): stopped there (steps of at most " +
                    shown(o.max_refinement_step_px) + " px, " + shown(o.max_refinement_total_px) + " px in all)");
      break;
    }
    found.shift += local.shift;
    found.sigma = local.sigma;
    if (local.at_window_edge) found.sigma = found.sigma.cwiseMax(Eigen::Vector2d::Constant(window));
    if (out.last_refinement_px < o.refinement_tolerance_px) break;
  }
  out.refinement_settled = !out.refinement_bounded && out.last_refinement_px < o.refinement_tolerance_px;
  if (!out.refinement_settled && !out.refinement_bounded)
    warn(out, "the shift refinement did not settle below " + shown(o.refinement_tolerance_px) + " px (last update " +
                  shown(out.last_refinement_px) + " px)");
}

}  // namespace

double match_score(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const std::vector<bool>& border_faces,
                   const sensor::Sensor& s, const Image<float>& photo, const PhotoGradient& gradient,
                   const std::optional<Eigen::Vector3d>& sun, const MultiViewOptions& options, int smoothing) {
  const SearchContext c{scene, mesh, border_faces, std::nullopt, options};
  const ModelView m = model_view(c, s, sun);
  if (sun) return shading_match(photo, m.shading, &m.open_border, smoothing);
  return align_edges(gradient, m.edges, 1).score_at_zero;
}

ViewShift shift_of_view(const io::View& view, const sensor::Sensor& s, const Image<float>& photo,
                        const PhotoGradient& gradient, const SearchContext& c, Image<float>& boundaries) {
  const MultiViewOptions& o = c.options;
  ViewShift out;
  out.name = view.name;
  const auto sun = sun_for_edges(view, c.frame, o.edges, o.toward_sun);
  out.edge_model = sun ? "shading" : "geometric";
  const bool shading = sun && o.search != SearchScore::Edges;
  out.search = shading ? "shading" : "edges";
  out.match_measure = sun ? "gradient correlation with the predicted shading" : "oriented-edge score";
  const ModelView model = model_view(c, s, sun);
  Found found = search(model, photo, gradient, shading, o.radius);
  boundaries = model_boundaries(model_edge_strength(model.buffer.ids, model.buffer.depth, c.mesh, {}));
  out.peak_ratio = found.peak_ratio;
  out.peak_z = found.peak_z;
  out.smoothing_px = found.smoothing;
  out.score_at_zero = found.at_zero;
  out.best_score = found.best;
  if (view.rpc) refine(view, s, photo, gradient, c, sun, shading, found, out);
  out.shift_px = found.shift;
  out.sigma_px = found.sigma;
  if (const auto edge = search_edge_warning(found.shift.x(), found.shift.y(), o.radius)) {
    out.at_search_edge = true;
    warn(out, *edge);
  }
  // No shift lies 3 px away in a window of less than 3 px: the ratio is unknown (0), not weak.
  if (shading) {
    out.weak_peak = found.peak_z < o.weak_peak_z;
    if (out.weak_peak)
      warn(out, "weak evidence: the best shift stands only " + shown(found.peak_z) +
                    " standard errors above any shift 3 px or more away (" + shown(o.weak_peak_z) + " expected)");
  } else {
    out.weak_peak = found.peak_ratio > 0 && found.peak_ratio < o.weak_peak_ratio;
    if (out.weak_peak)
      warn(out, "weak evidence: the best shift scores only " + shown(found.peak_ratio) + " times any shift 3 px or more away (" +
                    shown(o.weak_peak_ratio) + " expected)");
  }
  // The check: the model through the shifted camera against the photo, by the search's measure (without a sun
  // the edges'), against the camera as given.
  out.match_before = sun ? shading_match(photo, model.shading, &model.open_border, found.smoothing)
                          : align_edges(gradient, model.edges, 1).score_at_zero;
  if (view.rpc) {
    const auto shifted = shifted_sensor(s, view, view.rpc_image_shift + out.shift_px, c.frame);
    out.match_after_shift = match_score(c.scene, c.mesh, c.border_faces, *shifted, photo, gradient, sun, o, found.smoothing);
  }
  return out;
}

}  // namespace umbra::registration::detail
