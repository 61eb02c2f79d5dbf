#include "io/colmap_model.hpp"

#include "core/error.hpp"

namespace umbra::io {

ColmapModel read_colmap_model(const std::filesystem::path& dir, ColmapFormat format) {
  if (!std::filesystem::is_directory(dir)) fail(dir.string(), "", "not a folder (expected a COLMAP sparse model)");
  return format == ColmapFormat::Binary ? read_colmap_binary(dir) : read_colmap_text(dir);
}

ColmapModel read_colmap_model(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) fail(dir.string(), "", "not a folder (expected a COLMAP sparse model)");
  if (std::filesystem::exists(dir / "cameras.bin")) return read_colmap_binary(dir);
  if (std::filesystem::exists(dir / "cameras.txt")) return read_colmap_text(dir);
  fail(dir.string(), "", "no cameras.bin or cameras.txt: not a COLMAP sparse model");
}

void check_consistency(const ColmapModel& model) {
  const std::string images_file = model.source + "/images";
  for (const auto& [id, image] : model.images) {
    if (!model.cameras.count(image.camera_id))
      fail(images_file, "image " + std::to_string(id), "CAMERA_ID " + std::to_string(image.camera_id) + " does not exist");
    for (std::size_t i = 0; i < image.points2d.size(); ++i) {
      const auto& p = image.points2d[i];
      if (!p.xy.allFinite())
        fail(images_file, "image " + std::to_string(id), "observation " + std::to_string(i) + " is not finite");
      if (p.point3d_id != kNoPoint3D && !model.points3d.count(p.point3d_id))
        fail(images_file, "image " + std::to_string(id),
             "observation " + std::to_string(i) + " references point3D " + std::to_string(p.point3d_id) +
                 " that does not exist");
    }
  }
  const std::string points_file = model.source + "/points3D";
  for (const auto& [id, point] : model.points3d) {
    for (const auto& t : point.track) {
      const auto it = model.images.find(t.image_id);
      if (it == model.images.end())
        fail(points_file, "point3D " + std::to_string(id), "track references image " + std::to_string(t.image_id) + " that does not exist");
      if (t.point2d_idx >= it->second.points2d.size())
        fail(points_file, "point3D " + std::to_string(id),
             "track references observation " + std::to_string(t.point2d_idx) + " of image " +
                 std::to_string(t.image_id) + ", which has " + std::to_string(it->second.points2d.size()));
      if (it->second.points2d[t.point2d_idx].point3d_id != id)
        fail(points_file, "point3D " + std::to_string(id),
             "track element (image " + std::to_string(t.image_id) + ", observation " + std::to_string(t.point2d_idx) +
                 ") does not point back at this point");
    }
  }
}

}  // namespace umbra::io
