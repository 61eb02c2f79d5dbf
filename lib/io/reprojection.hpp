#pragma once
// Reprojects every 3D point of a COLMAP model into every image that observes it with umbra's camera models,
// reproducing the figures COLMAP stores (each point's ERROR) and prints (model_analyzer's mean reprojection error).
#include <cstdint>
#include <map>
#include <vector>

#include "io/colmap_model.hpp"

namespace umbra::io {

struct PointReprojection {
  std::uint64_t point3d_id;
  double error_px;         // mean over the track, umbra's cameras
  double colmap_error_px;  // COLMAP's stored ERROR
};

struct ImageReprojection {
  double mean_error_px = 0;
  std::size_t observations = 0;
};

struct ReprojectionReport {
  double mean_over_points_px = 0;        // COLMAP's "Mean reprojection error"
  double mean_over_observations_px = 0;  // every observation counts once
  std::size_t points = 0, observations = 0;
  std::size_t failed_projections = 0;    // observations whose point the camera cannot image
  std::map<std::uint32_t, ImageReprojection> per_image;
  std::vector<PointReprojection> per_point;
  double max_difference_px = 0;  // largest |error - COLMAP's ERROR| over points
  std::uint64_t max_difference_point = 0;
};

ReprojectionReport reproject_model(const ColmapModel& model);

}  // namespace umbra::io
