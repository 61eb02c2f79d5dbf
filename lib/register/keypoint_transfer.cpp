#include "core/statistics.hpp"
#include "register/keypoint_transfer.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

namespace umbra::registration {

namespace {

struct Residual {
  std::uint32_t image;
  Eigen::Vector2d r;
};

TransferStats stats_of(const std::vector<Eigen::Vector2d>& residuals, std::size_t outliers) {
  std::vector<double> dx, dy, norm;
  for (const auto& r : residuals) {
    dx.push_back(r.x());
    dy.push_back(r.y());
    norm.push_back(r.norm());
  }
  return {residuals.size(), outliers, median(dx), median(dy), median(norm)};
}

}  // namespace

TransferReport transfer_keypoints(const raycast::Scene& scene, const io::ColmapModel& model, double gate_px) {
  std::vector<const io::ColmapPoint3D*> points;
  for (const auto& [id, p] : model.points3d) points.push_back(&p);
  tbb::enumerable_thread_specific<std::vector<Residual>> kept, rejected;
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    const auto& track = points[i]->track;
    for (const auto& from : track) {
      const auto& source = model.images.at(from.image_id);
      const auto& camera = model.cameras.at(source.camera_id).camera;
      const auto direction = camera.ray(source.points2d[from.point2d_idx].xy);
      if (!direction) continue;
      const Rigid3 world_from_cam = source.cam_from_world.inverse();
      const Eigen::Vector3d origin = world_from_cam.translation, ray = world_from_cam.rotation * *direction;
      const auto hit = scene.intersect(origin, ray);
      if (!hit) continue;
      const Eigen::Vector3d surface = origin + hit->distance * ray;
      for (const auto& to : track) {
        if (to.image_id == from.image_id) continue;
        const auto& target = model.images.at(to.image_id);
        const auto pixel = model.cameras.at(target.camera_id).camera.project(target.cam_from_world * surface);
        if (!pixel) continue;
        const Residual r{to.image_id, *pixel - target.points2d[to.point2d_idx].xy};
        (r.r.norm() <= gate_px ? kept : rejected).local().push_back(r);
      }
    }
  });
  std::map<std::uint32_t, std::vector<Eigen::Vector2d>> by_image;
  std::map<std::uint32_t, std::size_t> outliers_by_image;
  std::vector<Eigen::Vector2d> all;
  std::size_t outliers = 0;
  for (const auto& local : kept)
    for (const auto& r : local) {
      by_image[r.image].push_back(r.r);
      all.push_back(r.r);
    }
  for (const auto& local : rejected)
    for (const auto& r : local) {
      ++outliers_by_image[r.image];
      ++outliers;
    }
  TransferReport report;
  report.overall = stats_of(all, outliers);
  for (const auto& [image, residuals] : by_image) report.per_image[image] = stats_of(residuals, outliers_by_image[image]);
  return report;
}

}  // namespace umbra::registration
