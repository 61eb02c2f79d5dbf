// umbra-align: moves a COLMAP model (cameras and points) onto a mesh made elsewhere, by fitting the model's own
// 3D points to the surface, and writes the aligned views (and optionally the aligned model).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/tool.hpp"
#include "io/colmap_model.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "raycast/scene.hpp"
#include "register/keypoint_transfer.hpp"
#include "register/mesh_bundle.hpp"
#include "register/model_alignment.hpp"

namespace {

using namespace umbra;

nlohmann::json transfer_json(const registration::TransferStats& s) {
  return {{"transfers", s.transfers}, {"outliers", s.outliers}, {"median_dx_px", s.median_dx},
          {"median_dy_px", s.median_dy}, {"median_error_px", s.median_error}};
}

nlohmann::json transfer_report_json(const registration::TransferReport& r, const io::ColmapModel& model) {
  nlohmann::json per_image = nlohmann::json::object();
  for (const auto& [id, s] : r.per_image) per_image[model.images.at(id).name] = transfer_json(s);
  return {{"overall", transfer_json(r.overall)}, {"per_image", per_image}};
}

nlohmann::json report_json(const registration::AlignmentReport& r, const std::vector<std::string>& names) {
  const auto& m = r.target_from_model;
  const Eigen::AngleAxisd turn(m.rotation);
  nlohmann::json per_image = nlohmann::json::object();
  for (std::size_t g = 0; g < r.groups.size(); ++g)
    per_image[names[g]] = {{"inliers", r.groups[g].inliers},
                           {"median_distance_before", r.groups[g].median_before},
                           {"median_distance_after", r.groups[g].median_after},
                           {"signed_median_after", r.groups[g].signed_median_after}};
  return {{"converged", r.converged},
          {"iterations", r.iterations},
          {"observations", r.observations},
          {"rays_meeting_mesh", r.hits},
          {"inliers", r.inliers},
          {"inlier_gate", r.gate},
          {"condition", r.condition},
          {"uncertainty", r.uncertainty},
          {"median_distance_before", r.median_before},
          {"median_distance_after", r.median_after},
          {"mesh_from_model",
           {{"scale", m.scale},
            {"rotation_deg", turn.angle() * 180 / M_PI},
            {"rotation_axis", {turn.axis().x(), turn.axis().y(), turn.axis().z()}},
            {"translation", {m.translation.x(), m.translation.y(), m.translation.z()}}}},
          {"per_image", per_image}};
}

nlohmann::json bundle_json(const registration::MeshBundleReport& r) {
  nlohmann::json rounds = nlohmann::json::array();
  for (const auto& round : r.rounds)
    rounds.push_back({{"surface_points", round.surface_points},
                      {"sigma_px", round.sigma_px},
                      {"distance_sigma_px", round.distance_sigma_px},
                      {"change_p95_px", round.change_p95_px},
                      {"solver_iterations", round.solver_iterations},
                      {"solver_termination", round.solver_termination}});
  nlohmann::json cameras = nlohmann::json::object();
  for (std::size_t i = 0; i < r.intrinsics_before.size(); ++i)
    cameras[r.intrinsics_before[i].first] = {{"before", r.intrinsics_before[i].second},
                                             {"after", r.intrinsics_after[i].second}};
  for (const auto& [id, sigma] : r.intrinsics_sigma) cameras[id]["sigma"] = sigma;
  nlohmann::json images = nlohmann::json::object();
  for (const auto& image : r.images)
    images[image.name] = {{"reprojection_before_px", image.reprojection_before_px},
                          {"reprojection_after_px", image.reprojection_after_px},
                          {"rotation_change_deg", image.rotation_change_deg},
                          {"centre_change", image.centre_change}};
  return {{"converged", r.converged},
          {"refined_intrinsics", r.refined},
          {"cameras", cameras},
          {"reprojection_before_px", r.reprojection_before_px},
          {"reprojection_after_px", r.reprojection_after_px},
          {"surface_median_before", r.surface_median_before},
          {"surface_median_after", r.surface_median_after},
          {"surface_points_before", r.surface_points_before},
          {"surface_points_after", r.surface_points_after},
          {"condition", r.condition},
          {"rounds", rounds},
          {"per_image", images}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Fits a COLMAP model's 3D points to a mesh (robust point-to-plane, similarity or rigid) and writes the views\n"
      "of the moved cameras. Use it when the mesh comes from another pipeline (MVS, LiDAR, a GIS) and the model was\n"
      "only roughly put in its frame. The report (JSON) gives the motion and the point-to-surface distances.\n"
      "Example:\n"
      "  umbra-align sparse --mesh scene.ply --images photos -o views.jsonl --report align.json",
      "umbra-align"};
  std::string model_dir, mesh_path, image_dir, output = "-", report_path, model_out;
  bool rigid = false, check_only = false;
  registration::AlignmentOptions options;
  bool adjust = false;
  registration::MeshBundleOptions bundle;
  app.add_option("MODEL_DIR", model_dir, "COLMAP model folder (binary or text)")->required();
  app.add_option("--mesh", mesh_path, "the mesh to align to")->required();
  app.add_option("--images", image_dir, "folder of the photos; each view's image path is IMAGES/NAME");
  app.add_option("-o,--output", output, "aligned views file ('-' for stdout)");
  app.add_option("--report", report_path, "write the alignment report here (default: stderr)");
  app.add_option("--model-out", model_out, "also write the aligned model, COLMAP text form, into this folder");
  app.add_flag("--rigid", rigid, "fit a rigid motion (keep the model's scale)");
  app.add_flag("--check-only", check_only, "only report how well model and mesh agree; move nothing, write no views");
  app.add_option("--max-iterations", options.max_iterations, "bound on the re-weighted iterations")->check(CLI::Range(1, 1000));

  app.add_flag("--adjust", adjust,
               "after the motion, bundle-adjust intrinsics, poses and points with the points held to the mesh, so\n"
               "that the mesh projects where the photos show it (a mesh made with another calibration)");
  app.add_option("--intrinsics", bundle.intrinsics,
                 "with --adjust: the camera parameters to refine, by the model's names (fx,fy,cx,cy,k1,...), 'all'\n"
                 "(default) or 'none'")
      ->delimiter(',');
  app.add_option("--max-rounds", bundle.max_rounds, "with --adjust: bound on the association rounds")
      ->check(CLI::Range(1, 100));

  return run_tool(app, argc, argv, [&] {
    options.similarity = !rigid;
    io::ColmapModel model = io::read_colmap_model(model_dir);
    if (!model_out.empty() && std::filesystem::exists(model_out) &&
        std::filesystem::equivalent(model_out, model_dir))
      fail(model_out, "", "--model-out must not be the input model's folder");
    const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
    const raycast::Scene scene(mesh);

    std::vector<registration::PointObservation> observations;
    std::vector<std::string> names;
    for (const auto& [id, image] : model.images) {
      const Eigen::Vector3d centre = camera_center(image.cam_from_world);
      for (const auto& p : image.points2d)
        if (p.point3d_id != io::kNoPoint3D)
          observations.push_back({centre, model.points3d.at(p.point3d_id).xyz, int(names.size())});
      names.push_back(image.name);
    }
    const auto transfer_before = registration::transfer_keypoints(scene, model);
    if (check_only) {
      nlohmann::json json = {{"keypoint_transfer", transfer_report_json(transfer_before, model)}};
      TextOutput report_out(report_path);
      report_out.stream() << json.dump(2) << '\n';
      report_out.commit();
      return;
    }
    const auto report = registration::align_points_to_surface(scene, observations, options);
    const auto& motion = report.target_from_model;
    for (auto& [id, image] : model.images) image.cam_from_world = registration::moved_camera(image.cam_from_world, motion);
    for (auto& [id, point] : model.points3d) point.xyz = motion * point.xyz;
    nlohmann::json json = report_json(report, names);
    if (adjust) {
      if (bundle.intrinsics == std::vector<std::string>{"none"}) bundle.intrinsics.clear();
      const auto adjusted = registration::adjust_to_mesh(scene, model, bundle);
      json["mesh_bundle"] = bundle_json(adjusted);
      if (!adjusted.converged)
        log("warning: the mesh bundle adjustment did not converge in " + std::to_string(bundle.max_rounds) +
            " rounds (see the report's rounds)");
      log("mesh bundle: reprojection " + std::to_string(adjusted.reprojection_before_px) + " -> " +
          std::to_string(adjusted.reprojection_after_px) + " px, median point-to-mesh distance " +
          std::to_string(adjusted.surface_median_before) + " -> " + std::to_string(adjusted.surface_median_after));
    }
    const auto views = io::views_from_colmap(model, image_dir);
    json["keypoint_transfer_before"] = transfer_report_json(transfer_before, model);
    json["keypoint_transfer_after"] = transfer_report_json(registration::transfer_keypoints(scene, model), model);

    TextOutput out(output);
    io::write_views(out.stream(), views);
    if (!model_out.empty()) {
      std::filesystem::create_directories(model_out);
      io::write_colmap_text(model, model_out);
    }
    out.commit();
    write_report(report_path, json);
    log("aligned " + std::to_string(views.size()) + " views: median point-to-mesh distance " +
        std::to_string(report.median_before) + " -> " + std::to_string(report.median_after));
  });
}
