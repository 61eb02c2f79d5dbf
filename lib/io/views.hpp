#pragma once
// The views file: JSON Lines, one real or virtual image a line (DESIGN.md). Every tool after the import reads it.
//   {"name": "...", "image": "path", "camera": {"model": "OPENCV", "width": W, "height": H, "params": [...]},
//    "cam_from_world": {"rotation": [w, x, y, z], "translation": [x, y, z]}, "utc_time": "..."}
// or, for a satellite image, an RPC camera (no pose: the RPC maps geodetic points to pixels itself):
//   "camera": {"model": "RPC", "width": W, "height": H, "crop_offset": [col, row], "pixel_centre": "integer",
//              "image_shift": [dx, dy], "rpc": {"line_off": .., ..., "line_num": [20 numbers], ...}}
// or a sensor that does not exist yet, on a platform (sensor/platform_sensor.hpp): files or inline objects,
//   "camera": {"model": "SENSOR", "sensor": "pushbroom.json", "platform": "flight.json", "lines": 1000,
//              "band": "pan", "start_time_s": -0.5 | "centre_on": [x, y, z]}
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera/camera.hpp"
#include "camera/focal_plane.hpp"
#include "camera/rpc.hpp"
#include "core/rigid.hpp"
#include "io/colmap_model.hpp"

namespace umbra::io {

// A sensor file on a platform file. The platform is read with the scene's frame (sensor::make_sensor).
struct PlatformCamera {
  std::shared_ptr<const camera::FocalPlane> focal_plane;  // the sensor file, reduced to the view's band
  std::string band;
  nlohmann::json platform;     // the platform file's contents
  std::string platform_where;  // its file, or the views line, for messages
  int lines = 0;               // rows of a line sensor's image (an area sensor's are its detector's)
  std::optional<double> start_time_s;  // of row 0; default: the image centred on the platform's t = 0
  std::optional<Eigen::Vector3d> centre_on;  // or: the start that puts this point on the middle row
  nlohmann::json as_written;   // the views line's camera object, written back unchanged
  int width() const { return focal_plane->width(); }
  int height() const;
};

struct View {
  std::string name;
  std::string image;  // path of the real image, empty for a virtual view
  std::optional<camera::Camera> camera;  // a central camera with its pose, or
  Rigid3 cam_from_world;
  std::optional<camera::RpcCamera> rpc;  // an RPC camera, with
  Eigen::Vector2d rpc_image_shift{0, 0};  // a bias correction in pixels (umbra-register)
  std::optional<std::string> utc_time;
  std::optional<PlatformCamera> platform_camera;  // or a sensor on a platform

  int width() const { return camera ? camera->width() : rpc ? rpc->width() : platform_camera->width(); }
  int height() const { return camera ? camera->height() : rpc ? rpc->height() : platform_camera->height(); }
};

// Farther from the scene's origin than this, a camera's rays lose the scene in single precision (and Embree
// refuses origins beyond ~1.8e18): 1e8 m is past the geostationary orbit from the Earth's centre.
inline constexpr double kMaxCameraDistance = 1e8;

// A view's name is a clean relative path (no empty, '.' or '..' part, not absolute, no control character): it
// names the view's output files and, under a COLMAP image folder, its photo. Throws umbra::Error naming `where`.
void check_view_name(const std::string& name, const std::string& where);
// Throws umbra::Error naming `where` when the camera centre is farther than kMaxCameraDistance from the origin.
void check_camera_distance(const Rigid3& cam_from_world, const std::string& where);

nlohmann::json view_to_json(const View& view);
// `where` names the file and line for messages; `folder`, the views file's, is where relative sensor and
// platform paths start (path_beside).
View view_from_json(const nlohmann::json& j, const std::string& where, const std::string& folder = "");

// "-" reads stdin. A relative image path is taken relative to the views file's folder (stdin's: the current
// folder); one that exists only relative to the current folder (files written before this rule) is kept.
std::vector<View> read_views(const std::string& path);
// The view named `name` in the views file at `path`; throws umbra::Error naming the file when there is none.
View find_view(const std::string& path, const std::string& name);
// The view named `name` among `views` read from `path`, or with an empty name the only one; throws umbra::Error
// naming the file (and `option`, the command-line option that asked) when there is none or several.
const View& pick_view(const std::vector<View>& views, const std::string& path, const std::string& name,
                      const std::string& option = "");
// `views_path`: where `out` goes ("-": stdout); relative image paths (relative to the current folder) are written
// relative to that file's folder, so that the file can be read from anywhere and moved with its images.
void write_views(std::ostream& out, const std::vector<View>& views, const std::string& views_path = "-");

camera::Camera camera_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json camera_to_json(const camera::Camera& camera);
nlohmann::json rpc_to_json(const camera::RpcCamera& rpc, const Eigen::Vector2d& image_shift);

// One view per registered image of a COLMAP model, sorted by image name; image paths are image_dir/name.
std::vector<View> views_from_colmap(const ColmapModel& model, const std::string& image_dir);

}  // namespace umbra::io
