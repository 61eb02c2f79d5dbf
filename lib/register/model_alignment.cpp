#include "core/robust.hpp"
#include "core/statistics.hpp"
#include "register/model_alignment.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.hpp"

namespace umbra::registration {

Rigid3 moved_camera(const Rigid3& cam_from_model, const Similarity3& target_from_model) {
  // x_cam = Rc·x + tc with x = Rᵀ(y - t)/s; scaling the camera frame by s leaves the image unchanged.
  const Eigen::Matrix3d rotation = cam_from_model.rotation.toRotationMatrix() * target_from_model.rotation.transpose();
  Rigid3 out;
  out.rotation = Eigen::Quaterniond(rotation).normalized();
  out.translation = target_from_model.scale * cam_from_model.translation - rotation * target_from_model.translation;
  return out;
}

namespace {

constexpr int kScaleIterations = 5;
constexpr double kRejectSigmas = 8;    // beyond this a point is another surface's, not noise
constexpr double kCasterResolution = 1e-6;  // relative precision of float ray hits: the floor of noise and of steps

struct Residual {
  bool hit = false;
  double distance = 0;       // signed, along the normal turned toward the camera
  Eigen::Vector3d normal;    // toward the camera
  Eigen::Vector3d point;     // the moved model point
};

std::vector<Residual> residuals(const raycast::Scene& scene, const std::vector<PointObservation>& observations,
                                const Similarity3& motion) {
  std::vector<Residual> out(observations.size());
  tbb::parallel_for(std::size_t(0), observations.size(), [&](std::size_t i) {
    const Eigen::Vector3d centre = motion * observations[i].camera_center;
    const Eigen::Vector3d point = motion * observations[i].point;
    Eigen::Vector3d direction = point - centre;
    const double range = direction.norm();
    if (!(range > 0)) return;
    direction /= range;
    const auto hit = scene.intersect(centre, direction);
    if (!hit) return;
    Eigen::Vector3d normal = hit->geometric_normal;
    if (normal.dot(direction) > 0) normal = -normal;
    out[i] = {true, normal.dot(point - (centre + hit->distance * direction)), normal, point};
  });
  return out;
}

}  // namespace

AlignmentReport align_points_to_surface(const raycast::Scene& scene, const std::vector<PointObservation>& observations,
                                        const AlignmentOptions& options) {
  AlignmentReport report;
  report.observations = observations.size();
  if (observations.size() < options.min_inliers)
    throw Error("alignment: " + std::to_string(observations.size()) + " observations, at least " +
                std::to_string(options.min_inliers) + " needed");
  int groups = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& o : observations) {
    centre += o.point;
    groups = std::max(groups, o.group + 1);
  }
  centre /= double(observations.size());
  double size = 0;  // RMS spread of the points: the unit of rotation and scale steps, for conditioning
  for (const auto& o : observations) size += (o.point - centre).squaredNorm();
  size = std::sqrt(size / double(observations.size()));
  if (!(size > 0)) throw Error("alignment: all points coincide");

  Similarity3 motion;
  double sigma = 0;
  const int unknowns = options.similarity ? 7 : 6;
  std::vector<double> before_by_observation;
  std::vector<Residual> current = residuals(scene, observations, motion);
  for (int iteration = 0;; ++iteration) {
    std::vector<double> magnitudes;
    for (const auto& r : current)
      if (r.hit) magnitudes.push_back(std::abs(r.distance));
    if (magnitudes.size() < options.min_inliers)
      throw Error("alignment: only " + std::to_string(magnitudes.size()) + " of " + std::to_string(observations.size()) +
                  " rays from the cameras through their points meet the mesh; are the model and the mesh in the same frame?");
    // Robust scale of the distances; frozen after a few iterations so that the re-weighted fit can converge.
    if (iteration < kScaleIterations) sigma = std::max(robust_sigma(magnitudes), kCasterResolution * size);
    const double gate = 3 * sigma;
    if (iteration == 0) {
      before_by_observation.resize(current.size());
      for (std::size_t i = 0; i < current.size(); ++i) before_by_observation[i] = current[i].hit ? current[i].distance : NAN;
    }
    // Step in the moved frame: y -> (1 + ds)·R(w)·(y - c') + c' + dt, columns scaled by `size`.
    const Eigen::Vector3d moved_centre = motion * centre;
    Eigen::Matrix<double, 7, 7> normal_matrix = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> rhs = Eigen::Matrix<double, 7, 1>::Zero();
    std::size_t inliers = 0;
    for (const auto& r : current) {
      if (!r.hit || std::abs(r.distance) > kRejectSigmas * sigma) continue;
      const double weight = cauchy_weight(r.distance, sigma);
      const Eigen::Vector3d arm = (r.point - moved_centre) / size;
      Eigen::Matrix<double, 7, 1> row;
      row << arm.cross(r.normal), r.normal, options.similarity ? r.normal.dot(arm) : 0.0;
      normal_matrix += weight * row * row.transpose();
      rhs -= weight * row * r.distance;
      inliers += std::abs(r.distance) <= gate;
    }
    if (inliers < options.min_inliers)
      throw Error("alignment: only " + std::to_string(inliers) + " points lie within " + std::to_string(gate) +
                  " of the mesh (at least " + std::to_string(options.min_inliers) + " needed)");
    if (!options.similarity) normal_matrix(6, 6) = 1;
    const Eigen::MatrixXd constrained = normal_matrix.topLeftCorner(unknowns, unknowns);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(constrained);
    report.condition = eigen.eigenvalues()(unknowns - 1) / std::max(eigen.eigenvalues()(0), 1e-300);
    if (!(report.condition < 1e10))
      throw Error("alignment: the surface the points lie on leaves the motion unconstrained (condition " +
                  std::to_string(report.condition) + "); a single plane cannot fix a slide along itself");
    const Eigen::Matrix<double, 7, 1> step = normal_matrix.ldlt().solve(rhs);
    // The rotation and scale columns were divided by `size`, so their unknowns came out multiplied by it.
    const Eigen::Vector3d w = step.head<3>() / size;
    const double angle = w.norm();
    const Eigen::Matrix3d turn =
        angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    const double grow = 1 + step(6) / size;
    // Compose: new(x) = grow·turn·(motion(x) - c') + c' + dt.
    Similarity3 next;
    next.scale = grow * motion.scale;
    next.rotation = turn * motion.rotation;
    next.translation = grow * turn * (motion.translation - moved_centre) + moved_centre + step.segment<3>(3);
    motion = next;
    // Largest displacement of a point of the spread `size` by this step, relative to the scene.
    const double moved = (step.head<3>().norm() + std::abs(step(6)) + step.segment<3>(3).norm()) / size;
    report.iterations = iteration + 1;
    report.gate = gate;
    current = residuals(scene, observations, motion);
    // Correspondences jump between facets, so steps settle at a floor, not at zero: stop once they are far below
    // the fit's own standard error in its worst-determined direction.
    report.uncertainty = sigma / std::sqrt(std::max(eigen.eigenvalues()(0), 1e-300));
    if (moved < std::max(options.step_fraction * report.uncertainty / size, kCasterResolution)) {
      report.converged = true;
      break;
    }
    if (report.iterations >= options.max_iterations)
      throw Error("alignment: no convergence after " + std::to_string(options.max_iterations) +
                  " iterations (last step moved points by " + std::to_string(moved * size) + " model units)");
  }
  report.target_from_model = motion;

  std::vector<double> all_before, all_after;
  const auto group_count = std::size_t(groups);
  std::vector<std::vector<double>> before(group_count), after(group_count), signed_after(group_count);
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const auto& r = current[i];
    if (!r.hit) continue;
    ++report.hits;
    if (std::abs(r.distance) > report.gate) continue;
    ++report.inliers;
    const auto g = std::size_t(observations[i].group);
    after[g].push_back(std::abs(r.distance));
    signed_after[g].push_back(r.distance);
    all_after.push_back(std::abs(r.distance));
    if (std::isfinite(before_by_observation[i])) {
      before[g].push_back(std::abs(before_by_observation[i]));
      all_before.push_back(std::abs(before_by_observation[i]));
    }
  }
  report.median_before = median(all_before);
  report.median_after = median(all_after);
  for (int g = 0; g < groups; ++g)
    report.groups.push_back({after[std::size_t(g)].size(), median(before[std::size_t(g)]), median(after[std::size_t(g)]),
                             median(signed_after[std::size_t(g)])});
  return report;
}

}  // namespace umbra::registration
