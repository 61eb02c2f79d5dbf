#include "register/multi_view.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "raycast/item_buffer.hpp"
#include "register/edge_alignment.hpp"
#include "register/edges.hpp"
#include "register/predicted_edges.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"

namespace umbra::registration {

std::optional<Eigen::Vector3d> sun_for_edges(const io::View& view, const std::optional<geo::Frame>& frame, EdgeModel edges,
                                             const std::optional<Eigen::Vector3d>& toward_sun) {
  if (edges == EdgeModel::Geometric) return std::nullopt;
  if (toward_sun) return toward_sun->normalized();
  const bool known = view.utc_time && frame && frame->georeferenced();
  if (edges == EdgeModel::Auto && !known) return std::nullopt;
  return sun::toward_sun_of_view(view.name, view.utc_time, frame);  // Shading: throws, naming what is missing
}

namespace {

Image<float> boundaries_of(const raycast::ItemBuffer& buffer, const mesh::TriangleMesh& mesh, double crease_deg) {
  BoundaryOptions kinds;
  kinds.crease_deg = crease_deg;
  return model_boundaries(model_edge_strength(buffer.ids, buffer.depth, mesh, kinds));
}

// The model's edges through a sensor and its item buffer. Under a sun one shadow buffer gives both: the sensor's
// rays (an RPC view's, most of a render's cost) are cast once.
struct ModelEdges {
  raycast::ItemBuffer buffer;
  Image<float> edges;
};
ModelEdges edges_of(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const sensor::Sensor& s,
                    const std::optional<Eigen::Vector3d>& sun, double crease_deg) {
  if (!sun) {
    ModelEdges out{raycast::render_item_buffer(scene, s), {}};
    out.edges = boundaries_of(out.buffer, mesh, crease_deg);
    return out;
  }
  const shadow::ShadowBuffer shadows = shadow::render_shadow_buffer(scene, s, *sun);
  return {shadow::item_buffer_of(shadows), predicted_edges(mesh, shadows).boundaries};
}

// Edge pixels outside `kept` cleared: what a render cast only in part shows beyond its exact band.
void clear_outside(Image<float>& edges, const Image<std::uint8_t>& kept) {
  for (std::size_t i = 0; i < edges.pixels.size(); ++i)
    if (!kept.pixels[i]) edges.pixels[i] = 0;
}

// Pixels within `reach` (along rows and columns: a square) of an edge pixel of `edges` or of the image's border:
// an edge just outside the image can move in.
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

// The predicted edges after the image content moved by at most `moved` px since `previous` was found, casting
// only the band where they can be. An edge pixel depends on the buffer within 4 px of it (the blur, the
// gradient, the ridge test, the outline test), and an edge moves by the shift and at most 2 px of rounding:
// edges are kept within moved + 3 px of the old ones and cast 5 px beyond, which gives the full render's
// edges for a few percent of its rays (an RPC view's rays are most of a registration's time).
Image<float> shading_edges_near(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const sensor::Sensor& s,
                                const Eigen::Vector3d& sun, const Image<float>& previous, double moved) {
  const int keep = int(std::ceil(moved)) + 3;
  const Image<std::uint8_t> cast = near_edges(previous, keep + 5), kept = near_edges(previous, keep);
  shadow::ShadowOptions options;
  options.cast_only = &cast;
  Image<float> edges = predicted_edges(mesh, shadow::render_shadow_buffer(scene, s, sun, options)).boundaries;
  clear_outside(edges, kept);
  return edges;
}

// Edge residuals over all boundaries, and separately over creases (an object's own folds) and outlines.
// `kept`, where given, marks the pixels of a buffer cast only in part (Band) whose boundaries are exact: the maps
// are cleared elsewhere.
nlohmann::json residuals_by_kind(const raycast::ItemBuffer& buffer, const mesh::TriangleMesh& mesh,
                                 const PhotoGradient& photo, const Image<std::uint8_t>* kept = nullptr) {
  BoundaryOptions creases, outlines;
  creases.silhouettes = creases.object_changes = false;
  outlines.creases = false;
  // Two readings: any image edge within 5 px (texture included), and strong edges (above the score's
  // saturation, 4 median gradients) within 3 px, which is where the model's edge has a counterpart at all.
  // One item buffer serves the three kinds of boundary.
  auto json_of = [&](const BoundaryOptions& kinds) {
    auto map = model_boundaries(model_edge_strength(buffer.ids, buffer.depth, mesh, kinds));
    if (kept) clear_outside(map, *kept);
    const auto readings = edge_residuals(photo, map, {{5, 2.0}, {3, 4.0}});
    nlohmann::json j;
    for (std::size_t k = 0; k < readings.size(); ++k) {
      const auto& r = readings[k];
      j[k == 0 ? "any_within_5px" : "strong_within_3px"] = {{"edge_pixels", r.edge_pixels}, {"with_photo_edge", r.with_peak},
                                                            {"median_abs_px", r.median_abs_px}, {"within_1px", r.within_1px}};
    }
    return j;
  };
  return {{"all", json_of({})}, {"creases", json_of(creases)}, {"outlines", json_of(outlines)}};
}

// The most any vertex's projection moves from mesh a through sensor a to its counterpart in mesh b through sensor
// b (the meshes differ by a translation at most): a bound on how far the model's image moves. None where a
// vertex does not project through one of them.
std::optional<double> largest_motion(const mesh::TriangleMesh& a_mesh, const sensor::Sensor& a,
                                     const mesh::TriangleMesh& b_mesh, const sensor::Sensor& b) {
  double most = 0;
  for (std::size_t v = 0; v < a_mesh.vertices.size(); ++v) {
    const auto pa = a.project(a_mesh.vertices[v]), pb = b.project(b_mesh.vertices[v]);
    if (!pa || !pb) return std::nullopt;
    most = std::max(most, (*pb - *pa).norm());
  }
  return most;
}

// Where a residual render must cast: the model's boundaries (every kind) move by at most `moved` px from the
// search render's, so they lie within moved + 2 px of those (a boundary pixel rounds its edge by one). A
// boundary pixel is read from its own and its right and lower neighbours' ids and depths: cast one pixel
// further, the boundary maps inside `kept` are exact and empty outside it, and every residual (whatever
// blur it applies to the map) is the full render's. Without a bound on the motion everything is cast.
struct Band {
  std::optional<Image<std::uint8_t>> cast, kept;
  raycast::ItemBuffer buffer(const raycast::Scene& scene, const sensor::Sensor& s) const {
    raycast::ItemBufferOptions options;
    options.cast_only = cast ? &*cast : nullptr;
    return raycast::render_item_buffer(scene, s, options);
  }
  const Image<std::uint8_t>* kept_mask() const { return kept ? &*kept : nullptr; }
};
Band band_of(const Image<float>& searched, const std::optional<double>& moved, const MultiViewOptions& options) {
  Band band;
  if (options.full_renders || !moved || !(*moved < 0.25 * std::max(searched.width, searched.height))) return band;
  const int keep = int(std::ceil(*moved)) + 2;
  band.kept = near_edges(searched, keep);
  band.cast = near_edges(searched, keep + 1);
  return band;
}

// The sensor of `view` moved to `image_shift`: an RPC sensor keeps its starting grid.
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

// An RPC view can take a sub-pixel shift: re-render at the estimate until the update is small. Under a sun each
// render casts only the band around the last render's edges (shading_edges_near).
void refine_rpc_shift(const io::View& view, const sensor::Sensor& base, const PhotoGradient& photo,
                      const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const std::optional<geo::Frame>& frame,
                      const std::optional<Eigen::Vector3d>& sun, const MultiViewOptions& options,
                      Image<float> edges, EdgeAlignment& alignment, ViewShift& out) {
  Eigen::Vector2d total(alignment.best_dx, alignment.best_dy), rendered_at = Eigen::Vector2d::Zero();
  for (; out.refinements < options.max_refinements; ++out.refinements) {
    const auto sensor = shifted_sensor(base, view, view.rpc_image_shift + total, frame);
    edges = sun && !options.full_renders ? shading_edges_near(scene, mesh, *sensor, *sun, edges, (total - rendered_at).norm())
                                         : edges_of(scene, mesh, *sensor, sun, options.crease_deg).edges;
    rendered_at = total;
    const auto refined = align_edges(photo, edges, 3);
    const Eigen::Vector2d update(refined.best_dx, refined.best_dy);
    out.last_refinement_px = update.norm();
    total += update;
    alignment.sigma_dx = refined.sigma_dx;
    alignment.sigma_dy = refined.sigma_dy;
    if (out.last_refinement_px < options.refinement_tolerance_px) break;
  }
  out.refinement_settled = out.last_refinement_px < options.refinement_tolerance_px;
  if (!out.refinement_settled)
    warn(out, "the shift refinement did not settle below " + std::to_string(options.refinement_tolerance_px) +
                  " px (last update " + std::to_string(out.last_refinement_px) + " px)");
  alignment.best_dx = total.x();
  alignment.best_dy = total.y();
}

void check_photo_size(const io::View& view, const Image<float>& photo) {
  if (photo.width != view.width() || photo.height != view.height())
    fail(view.image, "", "image is " + std::to_string(photo.width) + "x" + std::to_string(photo.height) +
                             " but its camera is " + std::to_string(view.width()) + "x" + std::to_string(view.height()));
}

// s: the view's sensor; photo: its photo's gradient (check_photo_size first). `boundaries`: set to the model's
// boundary map of every kind as the search render shows it (for the residual renders' bands).
ViewShift shift_of_view(const io::View& view, const sensor::Sensor& s, const PhotoGradient& photo,
                        const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const std::optional<geo::Frame>& frame,
                        const MultiViewOptions& options, Image<float>& boundaries) {
  ViewShift out;
  out.name = view.name;
  const auto sun = sun_for_edges(view, frame, options.edges, options.toward_sun);
  out.edge_model = sun ? "shading" : "geometric";
  const ModelEdges model = edges_of(scene, mesh, s, sun, options.crease_deg);  // the search's and the residuals' before it
  auto alignment = align_edges(photo, model.edges, options.radius);
  out.residuals_before = residuals_by_kind(model.buffer, mesh, photo);
  boundaries = model_boundaries(model_edge_strength(model.buffer.ids, model.buffer.depth, mesh, {}));
  if (const auto edge = search_edge_warning(alignment.best_dx, alignment.best_dy, options.radius)) {
    out.at_search_edge = true;
    warn(out, *edge);
  }
  if (view.rpc) refine_rpc_shift(view, s, photo, scene, mesh, frame, sun, options, model.edges, alignment, out);
  const auto [lo, hi] = mesh.bounds();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double step = std::max(1e-3 * (hi - lo).norm(), 1e-9);
  const auto p0 = s.project(centre);
  if (!p0) fail(view.name, "", "the model's centre does not project into this view");
  for (int axis = 0; axis < 3; ++axis) {
    const auto p = s.project(centre + step * Eigen::Vector3d::Unit(axis));
    if (!p) fail(view.name, "", "the model's centre leaves the view when moved");
    out.jacobian.col(axis) = (*p - *p0) / step;
  }
  out.shift_px = {alignment.best_dx, alignment.best_dy};
  out.sigma_px = {alignment.sigma_dx, alignment.sigma_dy};
  out.peak_ratio = alignment.peak_ratio;
  // No shift lies 3 px away in a window of less than 3 px: the ratio is unknown (0), not weak.
  out.weak_peak = alignment.peak_ratio > 0 && alignment.peak_ratio < options.weak_peak_ratio;
  if (out.weak_peak)
    warn(out, "weak evidence: the best shift scores only " + shown(alignment.peak_ratio) +
                  " times any shift 3 px or more away; this view's shift, and the common translation it feeds, may be biased");
  out.score_at_zero = alignment.score_at_zero;
  out.best_score = alignment.best_score;
  return out;
}

// The translation that explains the shifts best (weighted by their sigmas, floored at 0.1 px). One view
// constrains two directions only: the translation is then the minimum-norm one (horizontal for a nadir view).
// A weak view's peak curvature says nothing of a shift 3 px away that scores nearly as well, nor does a peak on
// the search window's edge of the shifts beyond it: their sigmas are floored at 3 px, so that a prior in metres
// (the RPCs' stated bias) can weigh against them.
struct Translation {
  Eigen::Vector3d value, sigma;
  double condition;
};
// prior: the information (inverse covariance) of a zero-mean prior on the translation, added to the shifts'.
Translation common_translation(const std::vector<ViewShift>& shifts, const Eigen::Matrix3d& prior = Eigen::Matrix3d::Zero()) {
  Eigen::Matrix3d normal = prior;
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& v : shifts) {
    const double floor = v.weak_peak || v.at_search_edge ? 3.0 : 0.1;
    const Eigen::Vector2d sigma(std::max(v.sigma_px.x(), floor), std::max(v.sigma_px.y(), floor));
    for (int r = 0; r < 2; ++r) {
      const Eigen::RowVector3d row = v.jacobian.row(r) / sigma[r];
      normal += row.transpose() * row;
      rhs += row.transpose() * (v.shift_px[r] / sigma[r]);
    }
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(normal, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // the pseudo-inverse: free directions get none
  const double largest = svd.singularValues()(0);
  for (int k = 0; k < 3; ++k)
    if (svd.singularValues()(k) > 1e-9 * largest) {
      translation += svd.matrixV().col(k) * (svd.matrixU().col(k).dot(rhs) / svd.singularValues()(k));
      covariance += svd.matrixV().col(k) * svd.matrixV().col(k).transpose() / svd.singularValues()(k);
    }
  return {translation, covariance.diagonal().cwiseMax(0).cwiseSqrt(), largest / std::max(svd.singularValues()(2), 1e-300)};
}

// The prior's sigma: the option, else the mean stated bias of the RPC views (none unless every one states it).
std::optional<double> stated_bias(const std::vector<io::View>& views, const MultiViewOptions& options, std::string& source) {
  if (options.bias_sigma_m) {
    source = "given";
    return options.bias_sigma_m;
  }
  double sum = 0;
  int count = 0;
  for (const auto& v : views) {
    if (!v.rpc) continue;
    if (!v.rpc->coefficients().bias_stated()) return std::nullopt;
    sum += v.rpc->coefficients().err_bias_m;
    ++count;
  }
  if (count == 0) return std::nullopt;
  source = "ERR_BIAS of the RPCs";
  return sum / count;
}

// With weak evidence (or always, as asked), holds the horizontal part of the translation to the stated bias:
// a zero-mean prior of that sigma per horizontal axis (the frame's up is left to the shifts).
void hold_to_stated_bias(const std::vector<io::View>& views, const std::optional<geo::Frame>& frame,
                         const MultiViewOptions& options, Translation& translation, MultiViewReport& report) {
  if (options.bias_prior == BiasPrior::Never) return;
  if (options.bias_prior == BiasPrior::WhenWeak && !report.absolute_poorly_determined) return;
  report.bias_sigma = stated_bias(views, options, report.bias_source);
  if (!report.bias_sigma) {
    if (report.absolute_poorly_determined)
      report.absolute_warnings.push_back("no stated bias (ERR_BIAS) to hold the translation to");
    return;
  }
  const Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d horizontal = Eigen::Matrix3d::Identity() - up * up.transpose();
  translation = common_translation(report.views, horizontal / (*report.bias_sigma * *report.bias_sigma));
  report.bias_prior_applied = true;
  report.absolute_warnings.push_back("the translation is held to the stated bias (sigma " + shown(*report.bias_sigma) +
                                     " per horizontal axis): without it " + shown(report.translation_without_prior.norm()));
}

}  // namespace

MultiViewResult register_views(const std::vector<io::View>& views, const std::vector<Image<float>>& photos,
                               const mesh::TriangleMesh& mesh, const std::optional<geo::Frame>& frame,
                               const MultiViewOptions& options) {
  if (photos.size() != views.size()) throw Error("registration: one photo per view expected");
  if (views.empty()) throw Error("registration: no views");
  const raycast::Scene scene(mesh);
  MultiViewResult result;
  result.views = views;
  Progress progress("registering views", views.size(), "views");
  std::vector<PhotoGradient> gradients;  // each photo's: the search, refinements and residuals all read it
  std::vector<Image<float>> searched(views.size());  // each search render's boundaries
  std::vector<std::unique_ptr<sensor::Sensor>> sensors;  // as given: made once (an RPC sensor localizes its grid)
  for (std::size_t i = 0; i < views.size(); ++i) {
    check_photo_size(views[i], photos[i]);
    gradients.push_back(photo_gradient(photos[i]));
    sensors.push_back(sensor::make_sensor(views[i], frame));
    result.report.views.push_back(
        shift_of_view(views[i], *sensors[i], gradients[i], scene, mesh, frame, options, searched[i]));
    if (views[i].rpc) result.views[i].rpc_image_shift += result.report.views.back().shift_px;
    progress.advance();
  }
  Translation translation = common_translation(result.report.views);
  result.report.translation_without_prior = translation.value;
  for (const auto& v : result.report.views) {
    if (v.weak_peak) result.report.absolute_warnings.push_back(v.name + ": weak peak (ratio " + shown(v.peak_ratio) + ")");
    if (v.at_search_edge) result.report.absolute_warnings.push_back(v.name + ": best shift on the search window's edge");
    if (v.weak_peak || v.at_search_edge) result.report.absolute_poorly_determined = true;
  }
  hold_to_stated_bias(views, frame, options, translation, result.report);
  result.report.model_translation = translation.value;
  result.report.translation_sigma = translation.sigma;
  result.report.condition = translation.condition;
  result.moved = mesh;
  for (auto& v : result.moved.vertices) v += result.report.model_translation;
  const raycast::Scene moved_scene(result.moved);
  for (std::size_t i = 0; i < views.size(); ++i) {
    ViewShift& v = result.report.views[i];
    v.explained_px = v.jacobian * result.report.model_translation;
    v.relative_px = v.shift_px - v.explained_px;
    v.disagreement_px = v.relative_px.norm();
    const sensor::Sensor& searched_through = *sensors[i];
    if (views[i].rpc) {
      const auto shifted = shifted_sensor(searched_through, views[i], result.views[i].rpc_image_shift, frame);
      const Band band = band_of(searched[i], largest_motion(mesh, searched_through, mesh, *shifted), options);
      v.residuals_after_shift = residuals_by_kind(band.buffer(scene, *shifted), mesh, gradients[i], band.kept_mask());
    }
    // The model moved instead of the image: the view as given.
    const Band band = band_of(searched[i], largest_motion(mesh, searched_through, result.moved, searched_through), options);
    v.residuals_after_translation =
        residuals_by_kind(band.buffer(moved_scene, searched_through), result.moved, gradients[i], band.kept_mask());
  }
  progress.done("translation " + std::to_string(result.report.model_translation.norm()));
  return result;
}

nlohmann::json MultiViewReport::json() const {
  nlohmann::json per_view = nlohmann::json::array();
  for (const auto& v : views) {
    nlohmann::json j = {{"name", v.name},
                        {"shift_px", {v.shift_px.x(), v.shift_px.y()}},
                        {"sigma_px", {v.sigma_px.x(), v.sigma_px.y()}},
                        {"peak_ratio", v.peak_ratio},
                        {"refinements", v.refinements},
                        {"last_refinement_px", v.last_refinement_px},
                        {"refinement_settled", v.refinement_settled},
                        {"at_search_edge", v.at_search_edge},
                        {"edge_model", v.edge_model},
                        {"weak_peak", v.weak_peak},
                        {"warnings", v.warnings},
                        {"score_at_zero", v.score_at_zero},
                        {"best_score", v.best_score},
                        {"edge_residuals_before", v.residuals_before},
                        {"shift_explained_by_translation_px", {v.explained_px.x(), v.explained_px.y()}},
                        {"relative_shift_px", {v.relative_px.x(), v.relative_px.y()}},
                        {"disagreement_px", v.disagreement_px},
                        {"edge_residuals_after_translation", v.residuals_after_translation}};
    if (!v.residuals_after_shift.is_null()) j["edge_residuals_after_shift"] = v.residuals_after_shift;
    per_view.push_back(j);
  }
  return {{"model_translation", {model_translation.x(), model_translation.y(), model_translation.z()}},
          {"translation_sigma", {translation_sigma.x(), translation_sigma.y(), translation_sigma.z()}},
          {"absolute_poorly_determined", absolute_poorly_determined},
          {"absolute_warnings", absolute_warnings},
          {"bias_prior", {{"applied", bias_prior_applied},
                          {"sigma", bias_sigma ? nlohmann::json(*bias_sigma) : nlohmann::json(nullptr)},
                          {"source", bias_source},
                          {"translation_without_prior",
                           {translation_without_prior.x(), translation_without_prior.y(), translation_without_prior.z()}}}},
          {"condition", condition},
          {"views", per_view}};
}

}  // namespace umbra::registration
