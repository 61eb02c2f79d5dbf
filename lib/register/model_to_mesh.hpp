#pragma once
// umbra-align's work: a COLMAP model moved onto a mesh made elsewhere (robust point-to-plane fit of its own 3D
// points, similarity or rigid), optionally bundle-adjusted with its points held to the mesh, and the keypoint
// transfer check through the mesh before and after. The report is the tool's JSON.
#include <nlohmann/json.hpp>

#include "io/colmap_model.hpp"
#include "raycast/scene.hpp"
#include "register/mesh_bundle.hpp"
#include "register/model_alignment.hpp"

namespace umbra::registration {

struct ModelToMeshOptions {
  AlignmentOptions alignment;
  bool adjust = false;  // then the mesh bundle adjustment
  MeshBundleOptions bundle;
};

struct ModelToMeshResult {
  io::ColmapModel model;  // cameras and points moved (and adjusted)
  nlohmann::json report;
  bool bundle_converged = true;
};

// How well the model's keypoints transfer through the mesh (nothing moved): umbra-align --check-only.
nlohmann::json keypoint_transfer_report(const raycast::Scene& scene, const io::ColmapModel& model);

ModelToMeshResult align_model_to_mesh(io::ColmapModel model, const raycast::Scene& scene, const ModelToMeshOptions& options);

}  // namespace umbra::registration
