#pragma once
// Aligning a photo model with a mesh made elsewhere (for example an SfM model georeferenced or aligned to an MVS
// mesh by camera centres only): robust point-to-plane fit of the model's own 3D points to the surface the
// cameras see, as a similarity (or rigid motion) applied to the model. Seed section 2.1 assumes model and
// cameras agree; this is how umbra makes them agree, and how it measures how well they do.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/rigid.hpp"
#include "raycast/scene.hpp"

namespace umbra::registration {

// y = scale · rotation · x + translation.
struct Similarity3 {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return scale * (rotation * x) + translation; }
};

// A camera of the model after the model is moved by `target_from_model`: the same image of the moved scene.
Rigid3 moved_camera(const Rigid3& cam_from_model, const Similarity3& target_from_model);

// One observation of a 3D point: the camera centre that sees it and the point, both in the model's frame.
struct PointObservation {
  Eigen::Vector3d camera_center;
  Eigen::Vector3d point;
  int group = 0;  // which image, for per-image statistics
};

struct AlignmentOptions {
  bool similarity = true;        // false: rigid motion only (scale fixed at 1)
  int max_iterations = 50;
  double step_fraction = 0.25;   // converged when a step moves points by less than this times the fit's standard error
  std::size_t min_inliers = 30;
};

struct GroupResidual {
  std::size_t inliers = 0;
  double median_before = 0, median_after = 0;  // |signed distance to the surface|, model units
  double signed_median_after = 0;              // > 0: the points lie in front of the surface, toward the camera
};

struct AlignmentReport {
  Similarity3 target_from_model;
  bool converged = false;
  int iterations = 0;
  std::size_t observations = 0, hits = 0, inliers = 0;
  double median_before = 0, median_after = 0;  // |point-to-surface distance| over inliers
  double gate = 0;                             // inlier threshold (3 robust sigmas), model units
  double uncertainty = 0;                      // standard error of a point's motion in the worst direction, model units
  double condition = 0;                        // of the normal equations (large: a direction the surface cannot fix)
  std::vector<GroupResidual> groups;           // indexed by PointObservation::group
};

// Iteratively re-weighted point-to-plane fit: each observation's ray from its camera centre through the moved
// point meets the surface; the motion minimises the distances along the surface normals over the inliers
// (|distance| < gate, gate = 3 robust sigmas, re-estimated each iteration). Throws umbra::Error when too few
// rays meet the surface, when the surface leaves a direction of the motion unconstrained (a single plane),
// or when the fit does not converge within max_iterations.
AlignmentReport align_points_to_surface(const raycast::Scene& scene, const std::vector<PointObservation>& observations,
                                        const AlignmentOptions& options = {});

}  // namespace umbra::registration
