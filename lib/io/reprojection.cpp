#include "io/reprojection.hpp"

#include <cmath>

namespace umbra::io {

ReprojectionReport reproject_model(const ColmapModel& model) {
  ReprojectionReport report;
  std::map<std::uint32_t, double> image_sums;
  double sum_points = 0, sum_observations = 0;
  std::size_t compared = 0;  // points with a COLMAP error to compare with
  for (const auto& [id, point] : model.points3d) {
    double sum = 0;
    std::size_t counted = 0;
    for (const auto& t : point.track) {
      const ColmapImage& image = model.images.at(t.image_id);
      const camera::Camera& cam = model.cameras.at(image.camera_id).camera;
      const auto pixel = cam.project(image.cam_from_world * point.xyz);
      if (!pixel) {
        ++report.failed_projections;
        continue;
      }
      const double error = (*pixel - image.points2d[t.point2d_idx].xy).norm();
      sum += error;
      ++counted;
      image_sums[t.image_id] += error;
      report.per_image[t.image_id].observations += 1;
      sum_observations += error;
      ++report.observations;
    }
    if (counted == 0) continue;
    const double mean = sum / double(counted);
    report.per_point.push_back({id, mean, point.error});
    sum_points += mean;
    if (point.error == kNoColmapError) continue;  // COLMAP computed none: nothing to compare with
    const double diff = std::abs(mean - point.error);
    if (diff > report.max_difference_px || compared == 0) {
      report.max_difference_px = diff;
      report.max_difference_point = id;
    }
    ++compared;
  }
  report.points = report.per_point.size();
  if (report.points) report.mean_over_points_px = sum_points / double(report.points);
  if (report.observations) report.mean_over_observations_px = sum_observations / double(report.observations);
  for (auto& [id, stats] : report.per_image) stats.mean_error_px = image_sums[id] / double(stats.observations);
  return report;
}

}  // namespace umbra::io
