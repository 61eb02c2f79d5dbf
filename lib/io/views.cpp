#include "io/views.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <iostream>

#include "core/error.hpp"
#include "core/input_files.hpp"
#include "core/json_reader.hpp"

namespace umbra::io {

using nlohmann::json;

namespace {

const json& field(const json& j, const char* name, const std::string& where) {
  if (!j.is_object()) throw Error(located(where, "", "expected a JSON object"));
  const auto it = j.find(name);
  if (it == j.end()) throw Error(located(where, "", std::string(name) + ": missing"));
  return *it;
}

std::vector<double> numbers(const json& j, const std::string& what, const std::string& where, std::size_t expected) {
  if (!j.is_array()) throw Error(located(where, "", what + ": expected an array of numbers"));
  if (expected && j.size() != expected)
    throw Error(located(where, "", what + ": expected " + std::to_string(expected) + " values, got " + std::to_string(j.size())));
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number()) throw Error(located(where, "", what + ": expected numbers, got " + v.dump()));
    out.push_back(v.get<double>());
  }
  return out;
}

// Image sizes and line counts: read as 64-bit and bounded, so that 2^32 + 640 is refused instead of wrapping to 640.
constexpr long long kLargestSize = camera::kMaxImageSide;

int positive_int(const json& j, const std::string& what, const std::string& where) {
  if (!j.is_number_integer() || (j.is_number_unsigned() && j.get<unsigned long long>() > (1ULL << 62)) ||
      j.get<long long>() <= 0 || j.get<long long>() > kLargestSize)
    throw Error(located(where, "", what + ": expected a positive integer up to " + std::to_string(kLargestSize) + ", got " +
                                       j.dump()));
  return int(j.get<long long>());
}

}  // namespace

json camera_to_json(const camera::Camera& camera) {
  return {{"model", camera.info().name}, {"width", camera.width()}, {"height", camera.height()}, {"params", camera.params()}};
}

camera::Camera camera_from_json(const json& j, const std::string& where) {
  const json& model = field(j, "model", where);
  if (!model.is_string()) throw Error(located(where, "", "camera.model: expected a string"));
  const camera::ModelInfo* info = camera::find_model(model.get<std::string>());
  if (!info) throw Error(located(where, "", "camera.model: unknown model '" + model.get<std::string>() + "'"));
  const int width = positive_int(field(j, "width", where), "camera.width", where);
  const int height = positive_int(field(j, "height", where), "camera.height", where);
  const auto params = numbers(field(j, "params", where), "camera.params", where, 0);
  try {
    return camera::Camera(info->model, width, height, params);
  } catch (const Error& e) {
    throw Error(located(where, "", std::string("camera.params: ") + e.what()));
  }
}

json rpc_to_json(const camera::RpcCamera& camera, const Eigen::Vector2d& image_shift) {
  const auto& c = camera.coefficients();
  json j = {{"model", "RPC"},
          {"width", camera.width()},
          {"height", camera.height()},
          {"crop_offset", {camera.crop_offset().x(), camera.crop_offset().y()}},
          {"pixel_centre", camera.centre_at_integer() ? "integer" : "half"},
          {"image_shift", {image_shift.x(), image_shift.y()}},
          {"rpc",
           {{"line_off", c.line_off}, {"line_scale", c.line_scale}, {"samp_off", c.samp_off}, {"samp_scale", c.samp_scale},
            {"lat_off", c.lat_off}, {"lat_scale", c.lat_scale}, {"lon_off", c.lon_off}, {"lon_scale", c.lon_scale},
            {"height_off", c.height_off}, {"height_scale", c.height_scale}, {"line_num", c.line_num},
            {"line_den", c.line_den}, {"samp_num", c.samp_num}, {"samp_den", c.samp_den}}}};
  if (c.bias_stated()) j["rpc"]["err_bias_m"] = c.err_bias_m;
  if (c.err_rand_m > 0) j["rpc"]["err_rand_m"] = c.err_rand_m;
  return j;
}

namespace {

camera::RpcCamera rpc_from_json(const json& j, const std::string& where, Eigen::Vector2d& image_shift) {
  const int width = positive_int(field(j, "width", where), "camera.width", where);
  const int height = positive_int(field(j, "height", where), "camera.height", where);
  const auto offset = numbers(field(j, "crop_offset", where), "camera.crop_offset", where, 2);
  const json& centre = field(j, "pixel_centre", where);
  if (!centre.is_string() || (centre != "integer" && centre != "half"))
    throw Error(located(where, "", "camera.pixel_centre: expected \"integer\" or \"half\""));
  image_shift = {0, 0};
  if (j.contains("image_shift")) {
    const auto shift = numbers(j["image_shift"], "camera.image_shift", where, 2);
    image_shift = {shift[0], shift[1]};
  }
  const json& r = field(j, "rpc", where);
  camera::RpcCoefficients c;
  auto scalar = [&](const char* name) {
    const auto v = numbers(json::array({field(r, name, where)}), std::string("camera.rpc.") + name, where, 1)[0];
    if (!std::isfinite(v)) throw Error(located(where, "", std::string("camera.rpc.") + name + ": not finite"));
    return v;
  };
  auto polynomial = [&](const char* name, std::array<double, 20>& out) {
    const auto v = numbers(field(r, name, where), std::string("camera.rpc.") + name, where, 20);
    std::copy(v.begin(), v.end(), out.begin());
  };
  c.line_off = scalar("line_off");
  c.line_scale = scalar("line_scale");
  c.samp_off = scalar("samp_off");
  c.samp_scale = scalar("samp_scale");
  c.lat_off = scalar("lat_off");
  c.lat_scale = scalar("lat_scale");
  c.lon_off = scalar("lon_off");
  c.lon_scale = scalar("lon_scale");
  c.height_off = scalar("height_off");
  c.height_scale = scalar("height_scale");
  polynomial("line_num", c.line_num);
  polynomial("line_den", c.line_den);
  polynomial("samp_num", c.samp_num);
  polynomial("samp_den", c.samp_den);
  if (r.contains("err_bias_m")) c.err_bias_m = scalar("err_bias_m");
  if (r.contains("err_rand_m")) c.err_rand_m = scalar("err_rand_m");
  camera::check_rpc(c, where + " camera.rpc");
  return camera::RpcCamera(c, width, height, {offset[0], offset[1]}, centre == "integer");
}

}  // namespace

int PlatformCamera::height() const {
  return focal_plane->layout() == camera::FocalPlane::Layout::Area ? focal_plane->area_rows() : lines;
}

namespace {

std::string path_beside(const std::string& path, const std::string& folder);

// A file the views line names, read with the line's place in any error ("views.jsonl:3: camera.sensor: x.json:
// cannot open the file").
template <class Read>
auto read_named_file(const std::string& where, const std::string& key, Read read) {
  try {
    return read();
  } catch (const Error& e) {
    throw Error(located(where, "", "camera." + key + ": " + e.what()));
  }
}

PlatformCamera platform_camera_from_json(const json& j, const std::string& where, const std::string& folder) {
  JsonRecord r(j, where, "camera.");
  PlatformCamera out;
  out.as_written = j;
  r.string("model");
  const json& sensor = r.raw("sensor");
  camera::FocalPlane focal_plane = [&] {
    if (sensor.is_string()) {
      const std::string path = path_beside(sensor.get<std::string>(), folder);
      out.as_written["sensor"] = path;
      return read_named_file(where, "sensor", [&] { return camera::FocalPlane::read(path); });
    }
    if (sensor.is_object()) return camera::FocalPlane::from_json(sensor, where + ": camera.sensor");
    r.fail("sensor", "expected a sensor file's path or a sensor object");
  }();
  out.band = r.optional_string("band").value_or("");
  focal_plane = focal_plane.band(out.band, where + ": camera");
  const json& platform = r.raw("platform");
  if (platform.is_string()) {
    const std::string path = path_beside(platform.get<std::string>(), folder);
    out.as_written["platform"] = path;
    out.platform = read_named_file(where, "platform", [&] { return read_json_file(path); });
    out.platform_where = path;
  } else if (platform.is_object()) {
    out.platform = platform;
    out.platform_where = where + ": camera.platform";
  } else {
    r.fail("platform", "expected a platform file's path or a platform object");
  }
  if (focal_plane.layout() == camera::FocalPlane::Layout::Lines) out.lines = r.positive_int("lines");
  else if (r.has("lines")) r.fail("lines", "an area sensor's rows are its detector's");
  if (r.has("start_time_s") && r.has("centre_on")) r.fail("centre_on", "give start_time_s or centre_on, not both");
  if (r.has("start_time_s")) out.start_time_s = r.number("start_time_s");
  if (r.has("centre_on")) out.centre_on = r.vector3("centre_on");
  r.warn_unread();
  out.focal_plane = std::make_shared<const camera::FocalPlane>(std::move(focal_plane));
  return out;
}

}  // namespace

json view_to_json(const View& view) {
  json j = {{"name", view.name}, {"image", view.image}};
  if (view.platform_camera) {
    j["camera"] = view.platform_camera->as_written;
  } else if (view.rpc) {
    j["camera"] = rpc_to_json(*view.rpc, view.rpc_image_shift);
  } else {
    const auto& q = view.cam_from_world.rotation;
    const auto& t = view.cam_from_world.translation;
    j["camera"] = camera_to_json(*view.camera);
    j["cam_from_world"] = {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {t.x(), t.y(), t.z()}}};
  }
  if (view.utc_time) j["utc_time"] = *view.utc_time;
  return j;
}

namespace {

std::optional<std::string> utc_time_of(const json& j, const std::string& where) {
  if (!j.contains("utc_time")) return std::nullopt;
  if (!j["utc_time"].is_string())
    throw Error(located(where, "", "utc_time: expected an ISO 8601 string, got " + j["utc_time"].dump()));
  return j["utc_time"].get<std::string>();
}

}  // namespace

void check_view_name(const std::string& name, const std::string& where) {
  auto refuse = [&](const std::string& why) {
    throw Error(located(where, "", "name \"" + name + "\": " + why + " (a view's name also names its output files)"));
  };
  if (name.empty()) refuse("empty");
  if (name.size() > 1024) refuse("longer than 1024 characters");
  for (const unsigned char c : name)
    if (c < 0x20 || c == 0x7f) refuse("holds a control character");
  if (name.front() == '/') refuse("an absolute path; expected a path relative to the image folder");
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find('/', start), name.size());
    const std::string part = name.substr(start, end - start);
    if (part.empty() || part == "." || part == "..")
      refuse("a path with an empty, '.' or '..' part; expected one that stays inside its folder");
    start = end + 1;
  }
}

void check_camera_distance(const Rigid3& cam_from_world, const std::string& where) {
  const Eigen::Vector3d centre = -(cam_from_world.rotation.conjugate() * cam_from_world.translation);
  if (!(centre.norm() <= kMaxCameraDistance))
    throw Error(located(where, "", "cam_from_world: the camera centre is " + shown(centre.norm()) +
                                       " m from the origin; expected at most " + shown(kMaxCameraDistance) +
                                       " m (beyond, single-precision rays cannot reach the scene)"));
}

View view_from_json(const json& j, const std::string& where, const std::string& folder) {
  const json& name = field(j, "name", where);
  warn_unknown_keys(j, {"name", "image", "camera", "cam_from_world", "utc_time"}, where);
  if (!name.is_string()) throw Error(located(where, "", "name: expected a string"));
  check_view_name(name.get<std::string>(), where);
  std::string image;
  if (j.contains("image")) {
    if (!j["image"].is_string()) throw Error(located(where, "", "image: expected a path string"));
    image = j["image"].get<std::string>();
  }
  const json& camera_json = field(j, "camera", where);
  if (camera_json.is_object() && camera_json.contains("model") && camera_json["model"] == "SENSOR") {
    View view{name.get<std::string>(), image, std::nullopt, Rigid3{}, std::nullopt, {0, 0}, std::nullopt, std::nullopt};
    view.platform_camera = platform_camera_from_json(camera_json, where, folder);
    view.utc_time = utc_time_of(j, where);
    return view;
  }
  if (camera_json.is_object() && camera_json.contains("model") && camera_json["model"] == "RPC") {
    View view{name.get<std::string>(), image, std::nullopt, Rigid3{}, std::nullopt, {0, 0}, std::nullopt, std::nullopt};
    warn_unknown_keys(camera_json, {"model", "width", "height", "crop_offset", "pixel_centre", "image_shift", "rpc"}, where,
                      "camera.");
    view.rpc = rpc_from_json(camera_json, where, view.rpc_image_shift);
    view.utc_time = utc_time_of(j, where);
    return view;
  }
  const json& pose = field(j, "cam_from_world", where);
  const auto q = numbers(field(pose, "rotation", where), "cam_from_world.rotation", where, 4);
  const auto t = numbers(field(pose, "translation", where), "cam_from_world.translation", where, 3);
  Rigid3 cam_from_world{Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(t[0], t[1], t[2])};
  const double norm = cam_from_world.rotation.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1) > 1e-6 || !cam_from_world.translation.allFinite())
    throw Error(located(where, "", "cam_from_world: expected a unit quaternion and a finite translation"));
  cam_from_world.rotation.normalize();
  check_camera_distance(cam_from_world, where);
  warn_unknown_keys(camera_json, {"model", "width", "height", "params"}, where, "camera.");
  View view{name.get<std::string>(), image, camera_from_json(camera_json, where), cam_from_world, std::nullopt, {0, 0}, std::nullopt, std::nullopt};
  view.utc_time = utc_time_of(j, where);
  return view;
}

namespace {

namespace fs = std::filesystem;

// The folder relative paths of a views file are taken from: its own ("" for stdin: the current folder).
std::string folder_of(const std::string& views_path) {
  return views_path == "-" ? "" : fs::path(views_path).parent_path().string();
}

// A relative path in a views file (a photo, a sensor or platform file) is relative to the file's folder. Files
// written before that rule held paths relative to where the tool ran: when only that path exists, it is kept,
// so they still read.
std::string path_beside(const std::string& path, const std::string& folder) {
  if (path.empty() || folder.empty() || fs::path(path).is_absolute()) return path;
  const fs::path beside = (fs::path(folder) / path).lexically_normal();
  std::error_code ignored;
  if (fs::exists(beside, ignored) || !fs::exists(path, ignored)) return beside.string();
  return path;
}

// The image path as the views file at views_path holds it: relative to the file's folder (absolute paths and
// stdout's as they are).
std::string image_for(const std::string& image, const std::string& views_path) {
  if (image.empty() || views_path == "-" || fs::path(image).is_absolute()) return image;
  std::error_code failed;
  const fs::path folder = fs::absolute(views_path, failed).parent_path();
  const fs::path target = fs::absolute(image, failed);
  if (failed) return image;
  const fs::path relative = target.lexically_normal().lexically_relative(folder.lexically_normal());
  return relative.empty() ? image : relative.string();
}

}  // namespace

std::vector<View> read_views(const std::string& path) {
  std::ifstream file;
  std::istream* in = &std::cin;
  const std::string label = path == "-" ? "<stdin>" : path;
  if (path != "-") {
    open_input(path, "the views file");
    file.open(path);
    if (!file) fail(path, "", "cannot open views file");
    in = &file;
  }
  std::vector<View> views;
  std::map<std::string, std::size_t> first_line;  // of each name
  std::string line;
  for (std::size_t line_no = 1; std::getline(*in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = label + ":" + std::to_string(line_no);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception& e) {  // parse errors, and numbers beyond double (out_of_range.406)
      throw Error(located(where, "", std::string("not valid JSON: ") + e.what()));
    }
    views.push_back(view_from_json(j, where, folder_of(path)));
    views.back().image = path_beside(views.back().image, folder_of(path));
    declare_input(views.back().image, "the photo of view '" + views.back().name + "'");
    if (const auto first = first_line.emplace(views.back().name, line_no); !first.second)
      throw Error(located(where, "", "name \"" + views.back().name + "\": already the name of the view on line " +
                                         std::to_string(first.first->second)));
  }
  if (views.empty()) fail(label, "", "no views in the file");
  return views;
}

View find_view(const std::string& path, const std::string& name) {
  return pick_view(read_views(path), path, name);
}

const View& pick_view(const std::vector<View>& views, const std::string& path, const std::string& name,
                      const std::string& option) {
  const std::string asked = option.empty() ? "" : " (" + option + ")";
  if (name.empty()) {
    if (views.size() != 1) fail(path, "", "has " + std::to_string(views.size()) + " views: say which" + asked);
    return views.front();
  }
  for (const auto& v : views)
    if (v.name == name) return v;
  fail(path, "", "no view named '" + name + "'" + asked);
}

void write_views(std::ostream& out, const std::vector<View>& views, const std::string& views_path) {
  // What a reader refuses is not written: the same bounds (a plan asked for cameras 1.5e10 m away wrote them).
  for (const View& v : views)
    if (v.camera) check_camera_distance(v.cam_from_world, (views_path == "-" ? "<stdout>" : views_path) + ": view '" + v.name + "'");
  for (View v : views) {
    v.image = image_for(v.image, views_path);
    if (v.platform_camera)
      for (const char* key : {"sensor", "platform"})
        if (v.platform_camera->as_written[key].is_string())
          v.platform_camera->as_written[key] = image_for(v.platform_camera->as_written[key].get<std::string>(), views_path);
    out << view_to_json(v).dump() << '\n';
  }
}

std::vector<View> views_from_colmap(const ColmapModel& model, const std::string& image_dir) {
  std::vector<View> views;
  for (const auto& [id, image] : model.images) {
    const std::string where = model.source + ": image " + std::to_string(id);
    check_view_name(image.name, where);  // also keeps IMAGE_DIR/NAME inside IMAGE_DIR
    check_camera_distance(image.cam_from_world, where);
    const std::string path = image_dir.empty() ? image.name : image_dir + "/" + image.name;
    views.push_back({image.name, path, model.cameras.at(image.camera_id).camera, image.cam_from_world, std::nullopt, {0, 0},
                     std::nullopt, std::nullopt});
  }
  std::sort(views.begin(), views.end(), [](const View& a, const View& b) { return a.name < b.name; });
  return views;
}

}  // namespace umbra::io
