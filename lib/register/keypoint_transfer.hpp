#pragma once
// An image-space check of cameras against a mesh that does not depend on shading: each COLMAP keypoint's ray
// meets the mesh, and the hit, projected into the other images of the same track, should land on their
// keypoints. A mesh offset or scaled with respect to the cameras shows as a signed median residual.
#include <cstdint>
#include <map>

#include "io/colmap_model.hpp"
#include "raycast/scene.hpp"

namespace umbra::registration {

struct TransferStats {
  std::size_t transfers = 0;  // keypoint -> mesh -> other keypoint pairs within the gate
  std::size_t outliers = 0;   // pairs farther apart than the gate (occlusions, missing mesh, bad matches)
  double median_dx = 0, median_dy = 0;  // signed: where the transferred hit lands minus the keypoint, pixels
  double median_error = 0;              // median |residual|, pixels
};

struct TransferReport {
  TransferStats overall;
  std::map<std::uint32_t, TransferStats> per_image;  // by the image receiving the transfer
};

TransferReport transfer_keypoints(const raycast::Scene& scene, const io::ColmapModel& model, double gate_px = 10);

}  // namespace umbra::registration
