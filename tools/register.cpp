// umbra-register: estimates the correction that best aligns a model with its images, from the model's
// boundaries against the images' edges: an image shift per view and one 3D translation of the model for all.
#include <Eigen/Dense>
#include <iostream>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/tool.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "raycast/item_buffer.hpp"
#include "register/edge_alignment.hpp"
#include "register/edges.hpp"
#include "sensor/view_sensor.hpp"

namespace {

using namespace umbra;

constexpr int kMaxRefinements = 8;
constexpr double kRefinementTolerancePx = 0.05;

io::Image<float> boundaries_of(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const sensor::Sensor& s) {
  const auto buffer = raycast::render_item_buffer(scene, s);
  return registration::model_boundaries(registration::model_edge_strength(buffer.ids, buffer.depth, mesh));
}

// Edge residuals over all boundaries, and separately over creases (an object's own folds) and outlines.
nlohmann::json residuals_by_kind(const raycast::Scene& scene, const mesh::TriangleMesh& mesh, const sensor::Sensor& s,
                                 const io::Image<float>& photo) {
  registration::BoundaryOptions creases, outlines;
  creases.silhouettes = creases.object_changes = false;
  outlines.creases = false;
  // Two readings: any image edge within 5 px (texture included), and strong edges (above the score's
  // saturation, 4 median gradients) within 3 px, which is where the model's edge has a counterpart at all.
  // One item buffer serves the three kinds of boundary.
  const auto buffer = raycast::render_item_buffer(scene, s);
  auto json_of = [&](const registration::BoundaryOptions& kinds) {
    const auto map = registration::model_boundaries(registration::model_edge_strength(buffer.ids, buffer.depth, mesh, kinds));
    nlohmann::json j;
    for (const auto& [name, reach, strength] : {std::tuple{"any_within_5px", 5, 2.0}, std::tuple{"strong_within_3px", 3, 4.0}}) {
      const auto r = registration::edge_residuals(photo, map, reach, strength);
      j[name] = {{"edge_pixels", r.edge_pixels}, {"with_photo_edge", r.with_peak},
                 {"median_abs_px", r.median_abs_px}, {"within_1px", r.within_1px}};
    }
    return j;
  };
  return {{"all", json_of({})}, {"creases", json_of(creases)}, {"outlines", json_of(outlines)}};
}


}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Registers a model with its images: per view the image shift that puts the model's boundaries on the image's\n"
      "edges (oriented-edge score over a search window), then the one 3D translation of the model that explains\n"
      "those shifts best (weighted least squares over the views), with per-view disagreement and edge residuals\n"
      "(distance from the projected boundaries to the image's gradient peaks) before and after. Example:\n"
      "  umbra-register --views views.jsonl --mesh pyramid.ply --frame frame.json --radius 40 \\\n"
      "      -o registered.jsonl --mesh-out pyramid-registered.ply --report registration.json",
      "umbra-register"};
  std::string views_path, mesh_path, frame_path, output = "-", mesh_out, report_path;
  int radius = 20;
  app.add_option("--views", views_path, "views file")->required();
  app.add_option("--mesh", mesh_path, "the model")->required();
  app.add_option("--frame", frame_path, "the scene's frame file (needed by RPC views)");
  app.add_option("--radius", radius, "largest shift tried, pixels")->check(CLI::Range(1, 200));
  app.add_option("-o,--output", output, "views with each RPC view's image shift set ('-' for stdout)");
  app.add_option("--mesh-out", mesh_out, "the model moved by the common translation");
  app.add_option("--report", report_path, "registration report (JSON; default stderr)");
  return run_tool(app, argc, argv, [&] {
    std::optional<geo::Frame> frame;
    if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
    std::vector<io::View> views = io::read_views(views_path);
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);
    const auto [lo, hi] = mesh.bounds();
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    const double step = std::max(1e-3 * (hi - lo).norm(), 1e-9);

    nlohmann::json per_view = nlohmann::json::array();
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::vector<Eigen::Matrix<double, 2, 3>> jacobians;
    std::vector<Eigen::Vector2d> shifts;
    std::vector<io::Image<float>> photos;
    for (auto& view : views) {
      if (view.image.empty()) fail(views_path, view.name, "the view has no image to register with");
      photos.push_back(io::to_gray(io::read_image_float(view.image)));
      const auto& photo = photos.back();
      if (photo.width != view.width() || photo.height != view.height())
        fail(view.image, "", "image size differs from its camera's");
      const auto s = sensor::make_sensor(view, frame);
      const auto map = boundaries_of(scene, mesh, *s);
      auto alignment = registration::align_edges(photo, map, radius);
      const nlohmann::json before = residuals_by_kind(scene, mesh, *s, photo);
      // RPC views can take a sub-pixel shift: refine by re-rendering at the estimate until the update is small.
      int refinements = 0;
      double last_update = 0;
      if (view.rpc) {
        io::View trial = view;
        Eigen::Vector2d total(alignment.best_dx, alignment.best_dy);
        for (; refinements < kMaxRefinements; ++refinements) {
          trial.rpc_image_shift = view.rpc_image_shift + total;
          const auto refined = registration::align_edges(photo, boundaries_of(scene, mesh, *sensor::make_sensor(trial, frame)), 3);
          const Eigen::Vector2d update(refined.best_dx, refined.best_dy);
          last_update = update.norm();
          total += update;
          alignment.sigma_dx = refined.sigma_dx;
          alignment.sigma_dy = refined.sigma_dy;
          if (last_update < kRefinementTolerancePx) break;
        }
        if (last_update >= kRefinementTolerancePx)
          log(view.name + ": the shift refinement did not settle below " + std::to_string(kRefinementTolerancePx) +
              " px (last update " + std::to_string(last_update) + " px)");
        alignment.best_dx = total.x();
        alignment.best_dy = total.y();
      }
      // How the image of the model's centre moves per unit translation of the model.
      const auto p0 = s->project(centre);
      if (!p0) fail(view.name, "", "the model's centre does not project into this view");
      Eigen::Matrix<double, 2, 3> jacobian;
      for (int axis = 0; axis < 3; ++axis) {
        const auto p = s->project(centre + step * Eigen::Vector3d::Unit(axis));
        if (!p) fail(view.name, "", "the model's centre leaves the view when moved");
        jacobian.col(axis) = (*p - *p0) / step;
      }
      const Eigen::Vector2d shift(alignment.best_dx, alignment.best_dy);
      const Eigen::Vector2d sigma(std::max(alignment.sigma_dx, 0.1), std::max(alignment.sigma_dy, 0.1));
      for (int r = 0; r < 2; ++r) {
        const Eigen::RowVector3d row = jacobian.row(r) / sigma[r];
        normal += row.transpose() * row;
        rhs += row.transpose() * (shift[r] / sigma[r]);
      }
      jacobians.push_back(jacobian);
      shifts.push_back(shift);
      per_view.push_back({{"name", view.name},
                          {"shift_px", {shift.x(), shift.y()}},
                          {"sigma_px", {alignment.sigma_dx, alignment.sigma_dy}},
                          {"peak_ratio", alignment.peak_ratio},
                          {"refinements", refinements},
                          {"last_refinement_px", last_update},
                          {"score_at_zero", alignment.score_at_zero},
                          {"best_score", alignment.best_score},
                          {"edge_residuals_before", before}});
      if (view.rpc) view.rpc_image_shift += shift;
    }
    // One view constrains two directions only: keep the translation horizontal (minimum norm) then.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(normal, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    const double largest = svd.singularValues()(0);
    for (int k = 0; k < 3; ++k)
      if (svd.singularValues()(k) > 1e-9 * largest)
        translation += svd.matrixV().col(k) * (svd.matrixU().col(k).dot(rhs) / svd.singularValues()(k));
    mesh::TriangleMesh moved = mesh;
    for (auto& v : moved.vertices) v += translation;
    const raycast::Scene moved_scene(moved);

    for (std::size_t i = 0; i < views.size(); ++i) {
      const Eigen::Vector2d explained = jacobians[i] * translation;
      per_view[i]["shift_explained_by_translation_px"] = {explained.x(), explained.y()};
      per_view[i]["disagreement_px"] = (shifts[i] - explained).norm();
      if (views[i].rpc) {
        const auto shifted = sensor::make_sensor(views[i], frame);
        per_view[i]["edge_residuals_after_shift"] = residuals_by_kind(scene, mesh, *shifted, photos[i]);
      }
      io::View original = views[i];
      if (original.rpc) original.rpc_image_shift -= shifts[i];
      const auto s = sensor::make_sensor(original, frame);
      per_view[i]["edge_residuals_after_translation"] = residuals_by_kind(moved_scene, moved, *s, photos[i]);
    }
    const nlohmann::json report = {{"model_translation", {translation.x(), translation.y(), translation.z()}},
                                   {"condition", largest / std::max(svd.singularValues()(2), 1e-300)},
                                   {"views", per_view}};
    TextOutput out(output);
    io::write_views(out.stream(), views);
    if (!mesh_out.empty()) mesh::write_ply(mesh_out, moved);
    out.commit();
    write_report(report_path, report);
  });
}
