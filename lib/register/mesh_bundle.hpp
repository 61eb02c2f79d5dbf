#pragma once
// Bundle adjustment of a photo model against a fixed mesh. A mesh made by another pipeline (MVS with its own
// calibration, LiDAR, a city model) and an SfM model can each be self-consistent and still disagree by more than
// a similarity: a focal length or a principal point that differs moves every projected crease by pixels while
// the keypoints' reprojection error stays small. Here the model's 3D points are pulled onto the surface (robust
// point-to-plane terms) while the keypoints keep their reprojection terms, so the cameras' intrinsics and poses
// become those under which the mesh projects where the photos show it. The mesh fixes the gauge.
#include <string>
#include <vector>

#include "io/colmap_model.hpp"
#include "raycast/scene.hpp"

namespace umbra::registration {

struct MeshBundleOptions {
  // Intrinsic parameters to refine, by the names of the camera model's parameter list (COLMAP's: "fx", "cx",
  // "k1", ...); "all" refines every one. Empty: intrinsics stay as they are.
  std::vector<std::string> intrinsics{"all"};
  int max_rounds = 10;               // association rounds (closest surface, robust scales), each one solve
  int max_solver_iterations = 100;   // Levenberg-Marquardt iterations per round
  double round_tolerance_px = 0.01;  // converged when the 95th percentile of a round's projection changes is below
  // The surface term's scale: the mesh is trusted to this many pixels of the nearest photo at each point's range
  // (a fixed scale per point: a scale re-estimated from the residuals would shrink each round with them).
  double surface_sigma_px = 1;
  // Points farther from the surface than this many robust sigmas at the start (or surface sigmas, if more) get
  // no term: they lie on something the mesh lacks.
  double gate_sigmas = 3;
  std::size_t min_surface_points = 50;
};

struct MeshBundleRound {
  std::size_t surface_points = 0;  // points with a surface term
  double sigma_px = 0;             // robust scale of the reprojection residuals, pixels
  double distance_sigma_px = 0;    // robust scale of the point-to-surface distances, in pixels at their range
  double change_p95_px = 0;        // 95th percentile of how far the round moved each observation's projection
  int solver_iterations = 0;
  std::string solver_termination;
};

struct MeshBundleImage {
  std::string name;
  double reprojection_before_px = 0, reprojection_after_px = 0;  // mean over the image's observations
  double rotation_change_deg = 0;
  double centre_change = 0;  // model units
};

struct MeshBundleReport {
  bool converged = false;
  std::vector<MeshBundleRound> rounds;
  std::vector<std::string> refined;  // names of the refined intrinsic parameters
  std::vector<std::pair<std::string, std::vector<double>>> intrinsics_before, intrinsics_after;  // per camera id
  // Standard error of each parameter after the fit (0 where fixed), from the final round's covariance (the
  // residuals are scaled by their robust sigmas, so these are in the parameters' units); empty when the
  // covariance could not be computed.
  std::vector<std::pair<std::string, std::vector<double>>> intrinsics_sigma;
  double reprojection_before_px = 0, reprojection_after_px = 0;  // mean over observations
  double surface_median_before = 0, surface_median_after = 0;    // median |point-to-surface distance| of the gated
  std::size_t surface_points_before = 0, surface_points_after = 0;
  double condition = 0;  // of the surface terms' constraint on a similarity of the points (large: a free direction)
  std::vector<MeshBundleImage> images;
};

// Adjusts the model in place (cameras' intrinsics, image poses, 3D points and their stored errors). Throws
// umbra::Error when a parameter name is not the model's, when too few points meet the surface, when the surface
// leaves a motion of the points unconstrained (one plane), or when the solver fails; a run that reaches
// max_rounds without converging returns with converged = false.
MeshBundleReport adjust_to_mesh(const raycast::Scene& scene, io::ColmapModel& model,
                                const MeshBundleOptions& options = {});

}  // namespace umbra::registration
