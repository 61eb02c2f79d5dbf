#pragma once
// The views file: JSON Lines, one real or virtual image a line (DESIGN.md). Every tool after the import reads it.
//   {"name": "...", "image": "path", "camera": {"model": "OPENCV", "width": W, "height": H, "params": [...]},
//    "cam_from_world": {"rotation": [w, x, y, z], "translation": [x, y, z]}, "utc_time": "..."}
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "core/rigid.hpp"
#include "io/colmap_model.hpp"

namespace umbra::io {

struct View {
  std::string name;
  std::string image;  // path of the real image, empty for a virtual view
  camera::Camera camera;
  Rigid3 cam_from_world;
  std::optional<std::string> utc_time;
};

nlohmann::json view_to_json(const View& view);
// `where` names the file and line for messages.
View view_from_json(const nlohmann::json& j, const std::string& where);

std::vector<View> read_views(const std::string& path);  // "-" reads stdin
void write_views(std::ostream& out, const std::vector<View>& views);

camera::Camera camera_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json camera_to_json(const camera::Camera& camera);

// One view per registered image of a COLMAP model, sorted by image name; image paths are image_dir/name.
std::vector<View> views_from_colmap(const ColmapModel& model, const std::string& image_dir);

}  // namespace umbra::io
