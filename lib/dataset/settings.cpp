#include "dataset/settings.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/json_reader.hpp"

namespace umbra::dataset {

namespace {

// Names become folder and file names and make targets: keep them to a safe alphabet.
void check_name(const std::string& name, const std::string& where) {
  if (name.empty() || name.size() > 64 || name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") != std::string::npos ||
      name[0] == '.')
    throw Error(where + ": name \"" + name + "\": expected 1 to 64 letters, digits, '.', '_' or '-' (not starting with '.')");
}

template <typename T>
void check_unique(const std::vector<T>& items, const std::string& where) {
  std::set<std::string> seen;
  for (const auto& i : items)
    if (!seen.insert(i.name).second) throw Error(where + ": the name \"" + i.name + "\" is used twice");
}

Sun read_sun(const nlohmann::json& value, const std::string& where) {
  JsonRecord r(value, where);
  Sun sun;
  sun.name = r.string("name");
  check_name(sun.name, where);
  if (r.has("toward_sun")) {
    const Eigen::Vector3d t = r.vector3("toward_sun");
    if (!(t.norm() > 0)) r.fail("toward_sun", "expected a non-zero direction");
    const Eigen::Vector3d u = t.normalized();
    sun.toward_sun = {u.x(), u.y(), u.z()};
  } else if (r.has("elevation_deg") || r.has("azimuth_deg")) {
    const double e = r.number_in("elevation_deg", -90, 90) * M_PI / 180, a = r.number_in("azimuth_deg", -360, 360) * M_PI / 180;
    sun.toward_sun = {std::sin(a) * std::cos(e), std::cos(a) * std::cos(e), std::sin(e)};  // x east, y north, z up
  } else if (!r.boolean_or("own_light", false)) {
    r.fail("toward_sun", "expected toward_sun [x, y, z], elevation_deg with azimuth_deg, or \"own_light\": true");
  }
  r.warn_unread();
  return sun;
}

SensorSetting read_sensor(const nlohmann::json& value, const std::string& where) {
  JsonRecord r(value, where);
  SensorSetting s;
  s.name = r.string("name");
  check_name(s.name, where);
  s.noise_sigma = r.number_in_or("noise_sigma", 0, 1e9, 0);
  s.noise_gain = r.number_in_or("noise_gain", 0, 1e9, 0);
  s.noise_seed = r.integer_in_or("noise_seed", 0, (1ll << 62), 1);
  s.supersampling = int(r.integer_in_or("supersampling", 1, 16, 1));
  s.adaptive = r.boolean_or("adaptive", false);
  r.warn_unread();
  return s;
}

std::string scene_path(JsonRecord& scene, const std::string& key, bool required) {
  if (!required && !scene.has(key)) return "";
  const std::string p = scene.string(key);
  if (!std::filesystem::exists(p)) scene.fail(key, "no such file or folder: " + p);
  return p;
}

}  // namespace

std::vector<std::string> SensorSetting::render_arguments() const {
  std::vector<std::string> a;
  auto number = [](double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
  };
  if (noise_sigma > 0 || noise_gain > 0)
    a.insert(a.end(), {"--noise-sigma", number(noise_sigma), "--noise-gain", number(noise_gain), "--noise-seed",
                       std::to_string(noise_seed)});
  if (supersampling > 1) a.insert(a.end(), {"-k", std::to_string(supersampling)});
  if (adaptive) a.push_back("--adaptive");
  return a;
}

Settings read_settings(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  JsonRecord root(j, path);
  Settings s;
  s.path = path;
  JsonRecord scene = root.object("scene");
  s.views = scene_path(scene, "views", true);
  s.mesh = scene_path(scene, "mesh", true);
  s.frame = scene_path(scene, "frame", false);
  s.albedo_dir = scene_path(scene, "albedo_dir", false);
  s.light = scene_path(scene, "light", false);
  for (const auto& v : io::read_views(s.views)) s.real_views.push_back(v.name);
  if (scene.has("sources")) {
    const auto& names = scene.array("sources");
    for (const auto& n : names) {
      if (!n.is_string()) scene.fail("sources", "expected the names of real views (strings)");
      const std::string name = n.get<std::string>();
      if (std::find(s.real_views.begin(), s.real_views.end(), name) == s.real_views.end())
        scene.fail("sources", "no view named \"" + name + "\" in " + s.views);
      s.sources.push_back(name);
    }
  }
  scene.warn_unread();
  s.new_views_path = root.string("new_views");
  s.new_views = io::read_views(s.new_views_path);
  if (s.new_views.empty()) root.fail("new_views", "the views file " + s.new_views_path + " holds no view");
  for (const auto& v : s.new_views) check_name(v.name, s.new_views_path);
  check_unique(s.new_views, s.new_views_path);
  if (root.has("suns")) {
    const auto& suns = root.array("suns");
    for (std::size_t i = 0; i < suns.size(); ++i) s.suns.push_back(read_sun(suns[i], path + ": suns[" + std::to_string(i) + "]"));
  }
  if (s.suns.empty()) s.suns.push_back({"own", {}});
  check_unique(s.suns, path + ": suns");
  for (const auto& sun : s.suns)
    if (!sun.toward_sun.empty() && (s.albedo_dir.empty() || s.light.empty()))
      root.fail("scene", "sun \"" + sun.name + "\" relights: give scene.albedo_dir (umbra-albedo) and scene.light (umbra-fit-light)");
  if (root.has("sensors")) {
    const auto& sensors = root.array("sensors");
    for (std::size_t i = 0; i < sensors.size(); ++i)
      s.sensors.push_back(read_sensor(sensors[i], path + ": sensors[" + std::to_string(i) + "]"));
  }
  if (s.sensors.empty()) s.sensors.push_back({"nominal"});
  check_unique(s.sensors, path + ": sensors");
  if (root.has("truth")) s.truth = root.string("truth");
  if (root.has("format")) {
    s.format = root.string("format");
    if (s.format != "png" && s.format != "tif" && s.format != "exr") root.fail("format", "expected png, tif or exr");
  }
  root.warn_unread();
  return s;
}

}  // namespace umbra::dataset
