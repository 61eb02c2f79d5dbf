#pragma once
// The views file: JSON Lines, one real or virtual image a line (DESIGN.md). Every tool after the import reads it.
//   {"name": "...", "image": "path", "camera": {"model": "OPENCV", "width": W, "height": H, "params": [...]},
//    "cam_from_world": {"rotation": [w, x, y, z], "translation": [x, y, z]}, "utc_time": "..."}
// or, for a satellite image, an RPC camera (no pose: the RPC maps geodetic points to pixels itself):
//   "camera": {"model": "RPC", "width": W, "height": H, "crop_offset": [col, row], "pixel_centre": "integer",
//              "image_shift": [dx, dy], "rpc": {"line_off": .., ..., "line_num": [20 numbers], ...}}
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "camera/rpc.hpp"
#include "core/rigid.hpp"
#include "io/colmap_model.hpp"

namespace umbra::io {

struct View {
  std::string name;
  std::string image;  // path of the real image, empty for a virtual view
  std::optional<camera::Camera> camera;  // a central camera with its pose, or
  Rigid3 cam_from_world;
  std::optional<camera::RpcCamera> rpc;  // an RPC camera, with
  Eigen::Vector2d rpc_image_shift{0, 0};  // a bias correction in pixels (umbra-register)
  std::optional<std::string> utc_time;

  int width() const { return camera ? camera->width() : rpc->width(); }
  int height() const { return camera ? camera->height() : rpc->height(); }
};

nlohmann::json view_to_json(const View& view);
// `where` names the file and line for messages.
View view_from_json(const nlohmann::json& j, const std::string& where);

std::vector<View> read_views(const std::string& path);  // "-" reads stdin
// The view named `name` in the views file at `path`; throws umbra::Error naming the file when there is none.
View find_view(const std::string& path, const std::string& name);
// The view named `name` among `views` read from `path`, or with an empty name the only one; throws umbra::Error
// naming the file (and `option`, the command-line option that asked) when there is none or several.
const View& pick_view(const std::vector<View>& views, const std::string& path, const std::string& name,
                      const std::string& option = "");
void write_views(std::ostream& out, const std::vector<View>& views);

camera::Camera camera_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json camera_to_json(const camera::Camera& camera);
nlohmann::json rpc_to_json(const camera::RpcCamera& rpc, const Eigen::Vector2d& image_shift);

// One view per registered image of a COLMAP model, sorted by image name; image paths are image_dir/name.
std::vector<View> views_from_colmap(const ColmapModel& model, const std::string& image_dir);

}  // namespace umbra::io
