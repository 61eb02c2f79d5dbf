#include "register/multi_view.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "raycast/item_buffer.hpp"
#include "register/edge_alignment.hpp"
#include "register/edges.hpp"
#include "register/predicted_edges.hpp"
#include "register/view_shift.hpp"
#include "sensor/view_sensor.hpp"
#include "sun/sun.hpp"

namespace umbra::registration {

using detail::clear_outside;
using detail::near_edges;
using detail::shifted_sensor;

std::optional<Eigen::Vector3d> sun_for_edges(const io::View& view, const std::optional<geo::Frame>& frame, EdgeModel edges,
                                             const std::optional<Eigen::Vector3d>& toward_sun) {
  if (edges == EdgeModel::Geometric) return std::nullopt;
  if (toward_sun) return toward_sun->normalized();
  const bool known = view.utc_time && frame && frame->georeferenced();
  if (edges == EdgeModel::Auto && !known) return std::nullopt;
  return sun::toward_sun_of_view(view.name, view.utc_time, frame);  // Shading: throws, naming what is missing
}

namespace {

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

void check_photo_size(const io::View& view, const Image<float>& photo) {
  if (photo.width != view.width() || photo.height != view.height())
    fail(view.image, "", "image is " + std::to_string(photo.width) + "x" + std::to_string(photo.height) +
                             " but its camera is " + std::to_string(view.width()) + "x" + std::to_string(view.height()));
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

// Image motion of the model's centre per unit translation along each axis.
Eigen::Matrix<double, 2, 3> centre_jacobian(const io::View& view, const sensor::Sensor& s, const mesh::TriangleMesh& mesh) {
  const auto [lo, hi] = mesh.bounds();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double step = std::max(1e-3 * (hi - lo).norm(), 1e-9);
  const auto p0 = s.project(centre);
  if (!p0) fail(view.name, "", "the model's centre does not project into this view");
  Eigen::Matrix<double, 2, 3> jacobian;
  for (int axis = 0; axis < 3; ++axis) {
    const auto p = s.project(centre + step * Eigen::Vector3d::Unit(axis));
    if (!p) fail(view.name, "", "the model's centre leaves the view when moved");
    jacobian.col(axis) = (*p - *p0) / step;
  }
  return jacobian;
}

// Whether a view's shift goes into the views written: an RPC view's, found with clear evidence, that makes the
// model match the photo at least as well as the camera as given (or forced).
void decide_shift(const io::View& view, const MultiViewOptions& options, ViewShift& v) {
  if (!view.rpc) {
    v.refusals.push_back("a central camera takes no image shift: only the translation moves its model");
    return;
  }
  if (v.weak_peak) v.refusals.push_back("weak peak (ratio " + shown(v.peak_ratio) + ")");
  if (v.at_search_edge) v.refusals.push_back("the best shift is on the search window's edge");
  if (v.match_after_shift < v.match_before)
    v.refusals.push_back("the model matches the photo worse through the shifted camera (" + v.match_measure + " " +
                         shown(v.match_after_shift) + " < " + shown(v.match_before) + " as given)");
  v.shift_applied = v.refusals.empty() || options.force;
  if (!v.refusals.empty())
    detail::warn(v, std::string(options.force ? "applied although refused (--force): " : "shift not applied: ") +
                        v.refusals.front());
}

// Under the stated-bias prior each view's shift is held to it too: per image axis, the prior's sigma in pixels
// (the metres of ERR_BIAS through the view's horizontal motion per metre) against the shift's own, the
// posterior mean of a zero-mean prior and the measured shift.
Eigen::Vector2d held_shift(const ViewShift& v, double bias_sigma, const Eigen::Vector3d& up) {
  const Eigen::Matrix3d horizontal = Eigen::Matrix3d::Identity() - up * up.transpose();
  Eigen::Vector2d out;
  for (int r = 0; r < 2; ++r) {
    const double prior_px = bias_sigma * (v.jacobian.row(r) * horizontal).norm();
    const double floor = v.weak_peak || v.at_search_edge ? 3.0 : 0.1;
    const double sigma = std::max(v.sigma_px[r], floor);
    out[r] = v.shift_px[r] * prior_px * prior_px / (prior_px * prior_px + sigma * sigma);
  }
  return out;
}

// The translation goes into --mesh-out only where it is well determined and makes the model match its photos
// at least as well on average (or forced).
void decide_translation(const MultiViewOptions& options, MultiViewReport& report) {
  if (report.absolute_poorly_determined && !report.bias_prior_applied)
    report.translation_refusals.push_back("the translation is poorly determined");
  double before = 0, after = 0;
  for (const auto& v : report.views) {
    before += v.match_before;
    after += v.match_after_translation;
  }
  if (after < before)
    report.translation_refusals.push_back("the moved model matches the photos worse (mean " + shown(after / double(report.views.size())) +
                                          " < " + shown(before / double(report.views.size())) + " as given)");
  report.translation_applied = report.translation_refusals.empty() || options.force;
  for (const auto& r : report.translation_refusals)
    log(std::string("warning: ") + (options.force ? "translation applied although refused (--force): " : "translation not applied: ") + r);
}

// The residual renders: the edges after the shift (RPC views) and with the model moved.
void edge_residuals_after(const std::vector<io::View>& views, const std::vector<Image<float>>& searched,
                          const std::vector<std::unique_ptr<sensor::Sensor>>& sensors,
                          const std::vector<PhotoGradient>& gradients, const raycast::Scene& scene,
                          const mesh::TriangleMesh& mesh, const raycast::Scene& moved_scene,
                          const mesh::TriangleMesh& moved, const std::optional<geo::Frame>& frame,
                          const MultiViewOptions& options, MultiViewReport& report) {
  for (std::size_t i = 0; i < views.size(); ++i) {
    ViewShift& v = report.views[i];
    const sensor::Sensor& given = *sensors[i];
    if (views[i].rpc) {
      const auto shifted = shifted_sensor(given, views[i], views[i].rpc_image_shift + v.shift_px, frame);
      const Band band = band_of(searched[i], largest_motion(mesh, given, mesh, *shifted), options);
      v.residuals_after_shift = residuals_by_kind(band.buffer(scene, *shifted), mesh, gradients[i], band.kept_mask());
    }
    const Band band = band_of(searched[i], largest_motion(mesh, given, moved, given), options);
    v.residuals_after_translation = residuals_by_kind(band.buffer(moved_scene, given), moved, gradients[i], band.kept_mask());
  }
}

}  // namespace

MultiViewResult register_views(const std::vector<io::View>& views, const std::vector<Image<float>>& photos,
                               const mesh::TriangleMesh& mesh, const std::optional<geo::Frame>& frame,
                               const MultiViewOptions& options) {
  if (photos.size() != views.size()) throw Error("registration: one photo per view expected");
  if (views.empty()) throw Error("registration: no views");
  const raycast::Scene scene(mesh);
  const std::vector<bool> border_faces = mesh::faces_at_open_border(mesh);
  const detail::SearchContext context{scene, mesh, border_faces, frame, options};
  MultiViewResult result;
  MultiViewReport& report = result.report;
  result.views = views;
  Progress progress("registering views", views.size(), "views");
  std::vector<PhotoGradient> gradients;  // each photo's: the search, refinements and residuals all read it
  std::vector<Image<float>> searched(views.size());  // each search render's boundaries
  std::vector<std::unique_ptr<sensor::Sensor>> sensors;  // as given: made once (an RPC sensor localizes its grid)
  for (std::size_t i = 0; i < views.size(); ++i) {
    check_photo_size(views[i], photos[i]);
    gradients.push_back(photo_gradient(photos[i]));
    sensors.push_back(sensor::make_sensor(views[i], frame));
    report.views.push_back(detail::shift_of_view(views[i], *sensors[i], photos[i], gradients[i], context, searched[i]));
    report.views.back().jacobian = centre_jacobian(views[i], *sensors[i], mesh);
    progress.advance();
  }
  Translation translation = common_translation(report.views);
  report.translation_without_prior = translation.value;
  for (const auto& v : report.views) {
    if (v.weak_peak) report.absolute_warnings.push_back(v.name + ": weak peak (ratio " + shown(v.peak_ratio) + ")");
    if (v.at_search_edge) report.absolute_warnings.push_back(v.name + ": best shift on the search window's edge");
    if (v.weak_peak || v.at_search_edge) report.absolute_poorly_determined = true;
  }
  hold_to_stated_bias(views, frame, options, translation, report);
  report.model_translation = translation.value;
  report.translation_sigma = translation.sigma;
  report.condition = translation.condition;
  mesh::TriangleMesh moved = mesh;
  for (auto& p : moved.vertices) p += report.model_translation;
  const raycast::Scene moved_scene(moved);
  const Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
  for (std::size_t i = 0; i < views.size(); ++i) {
    ViewShift& v = report.views[i];
    v.explained_px = v.jacobian * report.model_translation;
    v.relative_px = v.shift_px - v.explained_px;
    v.disagreement_px = v.relative_px.norm();
    const auto sun = sun_for_edges(views[i], frame, options.edges, options.toward_sun);
    v.match_after_translation =
        detail::match_score(moved_scene, moved, border_faces, *sensors[i], photos[i], gradients[i], sun, options,
                            v.smoothing_px);  // a translation keeps the open border's faces
    decide_shift(views[i], options, v);
    if (!v.shift_applied) continue;
    v.applied_shift_px = report.bias_prior_applied ? held_shift(v, *report.bias_sigma, up) : v.shift_px;
    result.views[i].rpc_image_shift += v.applied_shift_px;
  }
  decide_translation(options, report);
  edge_residuals_after(views, searched, sensors, gradients, scene, mesh, moved_scene, moved, frame, options, report);
  result.moved = report.translation_applied ? std::move(moved) : mesh;
  progress.done("translation " + shown(report.model_translation.norm()) +
                (report.translation_applied ? "" : " (not applied)"));
  return result;
}

nlohmann::json MultiViewReport::json() const {
  nlohmann::json per_view = nlohmann::json::array();
  for (const auto& v : views) {
    nlohmann::json j = {{"name", v.name},
                        {"shift_px", {v.shift_px.x(), v.shift_px.y()}},
                        {"sigma_px", {v.sigma_px.x(), v.sigma_px.y()}},
                        {"peak_ratio", v.peak_ratio},
                        {"peak_z", v.peak_z},
                        {"smoothing_px", v.smoothing_px},
                        {"refinements", v.refinements},
                        {"last_refinement_px", v.last_refinement_px},
                        {"refinement_settled", v.refinement_settled},
                        {"refinement_bounded", v.refinement_bounded},
                        {"search", v.search},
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
                        {"edge_residuals_after_translation", v.residuals_after_translation},
                        {"match", {{"measure", v.match_measure}, {"as_given", v.match_before},
                                   {"after_translation", v.match_after_translation}}},
                        {"shift_applied", v.shift_applied},
                        {"applied_shift_px", {v.applied_shift_px.x(), v.applied_shift_px.y()}},
                        {"refusals", v.refusals}};
    if (!v.residuals_after_shift.is_null()) j["match"]["after_shift"] = v.match_after_shift;
    if (!v.residuals_after_shift.is_null()) j["edge_residuals_after_shift"] = v.residuals_after_shift;
    per_view.push_back(j);
  }
  return {{"model_translation", {model_translation.x(), model_translation.y(), model_translation.z()}},
          {"translation_sigma", {translation_sigma.x(), translation_sigma.y(), translation_sigma.z()}},
          {"absolute_poorly_determined", absolute_poorly_determined},
          {"translation_applied", translation_applied},
          {"translation_refusals", translation_refusals},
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
