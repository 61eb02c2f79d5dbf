#include "register/model_to_mesh.hpp"

#include <Eigen/Geometry>

#include "core/progress.hpp"
#include "register/keypoint_transfer.hpp"

namespace umbra::registration {

namespace {

nlohmann::json transfer_json(const TransferStats& s) {
  return {{"transfers", s.transfers}, {"outliers", s.outliers}, {"median_dx_px", s.median_dx},
          {"median_dy_px", s.median_dy}, {"median_error_px", s.median_error}};
}

nlohmann::json transfer_report_json(const TransferReport& r, const io::ColmapModel& model) {
  nlohmann::json per_image = nlohmann::json::object();
  for (const auto& [id, s] : r.per_image) per_image[model.images.at(id).name] = transfer_json(s);
  return {{"overall", transfer_json(r.overall)}, {"per_image", per_image}};
}

nlohmann::json report_json(const AlignmentReport& r, const std::vector<std::string>& names) {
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

nlohmann::json bundle_json(const MeshBundleReport& r) {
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

nlohmann::json keypoint_transfer_report(const raycast::Scene& scene, const io::ColmapModel& model) {
  return transfer_report_json(transfer_keypoints(scene, model), model);
}

ModelToMeshResult align_model_to_mesh(io::ColmapModel model, const raycast::Scene& scene, const ModelToMeshOptions& options) {
  std::vector<PointObservation> observations;
  std::vector<std::string> names;
  for (const auto& [id, image] : model.images) {
    const Eigen::Vector3d centre = camera_center(image.cam_from_world);
    for (const auto& p : image.points2d)
      if (p.point3d_id != io::kNoPoint3D) observations.push_back({centre, model.points3d.at(p.point3d_id).xyz, int(names.size())});
    names.push_back(image.name);
  }
  const nlohmann::json transfer_before = keypoint_transfer_report(scene, model);
  const auto alignment = align_points_to_surface(scene, observations, options.alignment);
  const auto& motion = alignment.target_from_model;
  for (auto& [id, image] : model.images) image.cam_from_world = moved_camera(image.cam_from_world, motion);
  for (auto& [id, point] : model.points3d) point.xyz = motion * point.xyz;
  ModelToMeshResult result;
  result.report = report_json(alignment, names);
  summary("median point-to-mesh distance " + std::to_string(alignment.median_before) + " -> " +
      std::to_string(alignment.median_after));
  if (options.adjust) {
    const auto adjusted = adjust_to_mesh(scene, model, options.bundle);
    result.report["mesh_bundle"] = bundle_json(adjusted);
    result.bundle_converged = adjusted.converged;
    if (!adjusted.converged)
      log("warning: the mesh bundle adjustment did not converge in " + std::to_string(options.bundle.max_rounds) +
          " rounds (see the report's rounds)");
    summary("mesh bundle: reprojection " + std::to_string(adjusted.reprojection_before_px) + " -> " +
        std::to_string(adjusted.reprojection_after_px) + " px, median point-to-mesh distance " +
        std::to_string(adjusted.surface_median_before) + " -> " + std::to_string(adjusted.surface_median_after));
  }
  result.report["keypoint_transfer_before"] = transfer_before;
  result.report["keypoint_transfer_after"] = keypoint_transfer_report(scene, model);
  result.model = std::move(model);
  return result;
}

}  // namespace umbra::registration
