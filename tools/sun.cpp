// umbra-sun: where the sun is, from a UTC time and a place, in azimuth/elevation and in the scene's frame.
#include <fstream>
#include <iostream>

#include "core/error.hpp"
#include "core/tool.hpp"
#include "geo/frame.hpp"
#include "io/views.hpp"
#include "mesh/mesh.hpp"
#include "raycast/scene.hpp"
#include "sensor/view_sensor.hpp"
#include "shadow/sun_from_shadows.hpp"
#include "shadow/sun_from_shading.hpp"
#include "sun/sun.hpp"

namespace {

using namespace umbra;

nlohmann::json sun_json(const sun::SunPosition& p, const std::optional<geo::Frame>& frame, const geo::Geodetic& place) {
  nlohmann::json j = {{"azimuth_deg", p.azimuth_deg},
                      {"elevation_deg", p.elevation_deg},
                      {"apparent_elevation_deg", p.apparent_elevation_deg},
                      {"apparent_zenith_deg", 90 - p.apparent_elevation_deg},
                      {"refraction_deg", p.refraction_deg},
                      {"distance_au", p.distance_au},
                      {"above_horizon", p.above_horizon},
                      {"toward_sun_enu", {p.toward_sun_enu.x(), p.toward_sun_enu.y(), p.toward_sun_enu.z()}}};
  if (!p.above_horizon) j["warning"] = "the sun is below the horizon: no direct light";
  if (frame) {
    // The place's east-north-up axes expressed in the frame's axes (they differ by the distance over the
    // Earth's radius; exact through ECEF).
    const auto motion = geo::rigid_between(geo::Frame::ecef(), *frame);
    const double phi = place.lat_deg * M_PI / 180, lambda = place.lon_deg * M_PI / 180;
    const Eigen::Vector3d east(-std::sin(lambda), std::cos(lambda), 0);
    const Eigen::Vector3d north(-std::sin(phi) * std::cos(lambda), -std::sin(phi) * std::sin(lambda), std::cos(phi));
    const Eigen::Vector3d up(std::cos(phi) * std::cos(lambda), std::cos(phi) * std::sin(lambda), std::sin(phi));
    const Eigen::Vector3d ecef = p.toward_sun_enu.x() * east + p.toward_sun_enu.y() * north + p.toward_sun_enu.z() * up;
    const Eigen::Vector3d in_frame = motion->rotation * ecef;
    j["toward_sun_frame"] = {in_frame.x(), in_frame.y(), in_frame.z()};
  }
  return j;
}

Eigen::Vector3d vector3(const nlohmann::json& j, const std::string& where, const std::string& what) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw Error(where + ": " + what + ": expected [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

Eigen::Vector2d pixel2(const nlohmann::json& j, const std::string& where, const std::string& what) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    throw Error(where + ": " + what + ": expected [column, row] (pixels, centre of the upper-left pixel at 0.5)");
  return {j[0].get<double>(), j[1].get<double>()};
}

// Measured sun: corner/shadow-tip pairs picked in the views, put in 3D through each view's ray and the mesh.
nlohmann::json sun_from_shadows(const std::string& pairs_path, const std::vector<io::View>& views, const std::string& mesh_path,
                                const std::optional<geo::Frame>& frame) {
  std::ifstream in(pairs_path);
  if (!in) fail(pairs_path, "", "cannot open the pairs file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    fail(pairs_path, "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.contains("pairs") || !j["pairs"].is_array()) fail(pairs_path, "pairs", "expected an array of pairs");
  const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
  const raycast::Scene scene(mesh);
  std::vector<shadow::ShadowPair> pairs;
  nlohmann::json used = nlohmann::json::array();
  for (std::size_t i = 0; i < j["pairs"].size(); ++i) {
    const auto& p = j["pairs"][i];
    const std::string where = pairs_path + ": pair " + std::to_string(i);
    // The view of corner_pixel and tip_pixel (points on the mesh, seen in one view).
    auto view_of_pair = [&]() -> const io::View& {
      if (!p.contains("view") || !p["view"].is_string()) throw Error(where + ": view: expected a view name");
      for (const auto& v : views)
        if (v.name == p["view"]) return v;
      throw Error(where + ": no view named " + p["view"].dump());
    };
    auto surface = [&](const Eigen::Vector2d& pixel, const char* what) {
      const auto ray = sensor::make_sensor(view_of_pair(), frame)->ray(pixel);
      const auto hit = ray ? scene.intersect(ray->origin, ray->direction) : std::nullopt;
      if (!hit) throw Error(where + ": " + what + " pixel sees no model");
      return Eigen::Vector3d(ray->origin + hit->distance * ray->direction);
    };
    nlohmann::json triangulations = nlohmann::json::object();
    // A point the mesh lacks (a post, a bollard, a shadow on ground the mesh does not cover): triangulated from
    // its pixel in two or more views.
    auto triangulated = [&](const nlohmann::json& list, const std::string& field) {
      if (!list.is_array() || list.size() < 2)
        throw Error(where + ": " + field + ": expected [{\"view\", \"pixel\"}, ...] in two or more views");
      std::vector<sensor::WorldRay> rays;
      for (const auto& c : list) {
        if (!c.contains("view") || !c.contains("pixel")) throw Error(where + ": " + field + ": each needs view and pixel");
        const io::View* other = nullptr;
        for (const auto& v : views)
          if (v.name == c["view"]) other = &v;
        if (!other) throw Error(where + ": " + field + ": no view named " + c["view"].dump());
        const auto ray = sensor::make_sensor(*other, frame)->ray(pixel2(c["pixel"], where, field + ".pixel"));
        if (!ray) throw Error(where + ": " + field + ": no ray through that pixel of " + other->name);
        rays.push_back(*ray);
      }
      const auto t = sensor::triangulate(rays);
      triangulations[field] = {{"views", rays.size()}, {"rms_distance", t.rms_distance},
                               {"max_angle_deg", t.max_angle_deg}};
      return t.point;
    };
    shadow::ShadowPair pair;
    if (p.contains("corner")) {
      pair.corner = vector3(p["corner"], where, "corner");
    } else if (p.contains("corner_pixel")) {
      pair.corner = surface(pixel2(p["corner_pixel"], where, "corner_pixel"), "the corner");
    } else if (p.contains("corner_pixels")) {
      pair.corner = triangulated(p["corner_pixels"], "corner_pixels");
    } else {
      throw Error(where + ": give corner [x, y, z], corner_pixel [column, row], or corner_pixels (two or more views)");
    }
    if (p.contains("tip_pixel")) {
      pair.tip = surface(pixel2(p["tip_pixel"], where, "tip_pixel"), "the shadow tip");
    } else if (p.contains("tip_pixels")) {
      pair.tip = triangulated(p["tip_pixels"], "tip_pixels");
    } else {
      throw Error(where + ": give tip_pixel [column, row], or tip_pixels (two or more views) for a tip off the mesh");
    }
    pairs.push_back(pair);
    used.push_back({{"view", p.value("view", "")}, {"corner", {pair.corner.x(), pair.corner.y(), pair.corner.z()}},
                    {"tip", {pair.tip.x(), pair.tip.y(), pair.tip.z()}}});
    if (!triangulations.empty()) used.back()["triangulated"] = triangulations;
  }
  const auto estimate = shadow::estimate_sun(pairs);
  Eigen::Vector3d up = frame ? frame->up() : Eigen::Vector3d::UnitZ();
  std::string up_from = frame ? "frame" : "default z";
  if (j.contains("up")) {
    up = vector3(j["up"], pairs_path, "up").normalized();
    up_from = "pairs file";
  }
  const Eigen::Vector3d& s = estimate.toward_sun;
  nlohmann::json out = {{"toward_sun_frame", {s.x(), s.y(), s.z()}},
                        {"elevation_above_ground_deg", std::asin(std::clamp(s.dot(up), -1.0, 1.0)) * 180 / M_PI},
                        {"up", {up.x(), up.y(), up.z()}},
                        {"up_from", up_from},
                        {"residuals_deg", estimate.residuals_deg},
                        {"rms_deg", estimate.rms_deg},
                        {"uncertainty_deg", std::isfinite(estimate.uncertainty_deg) ? nlohmann::json(estimate.uncertainty_deg)
                                                                                    : nlohmann::json("needs 3 pairs")},
                        {"pairs", used}};
  if (frame && frame->kind() == geo::Frame::Kind::Enu)
    out["azimuth_deg"] = std::fmod(std::atan2(s.x(), s.y()) * 180 / M_PI + 360, 360);
  return out;
}

// The sun that best explains the images' light and shade (shadow/sun_from_shading.hpp): each view alone, then
// all together; elevations above `up`.
nlohmann::json sun_from_shading_json(const std::vector<io::View>& views, const std::vector<std::string>& names,
                                     const std::string& mesh_path, const std::optional<geo::Frame>& frame,
                                     const Eigen::Vector3d& up, const shadow::ShadingOptions& options) {
  const mesh::TriangleMesh mesh = mesh::read_mesh(mesh_path);
  const raycast::Scene scene(mesh);
  std::vector<std::unique_ptr<sensor::Sensor>> sensors;
  std::vector<shadow::ShadingImage> images;
  std::vector<std::string> used;
  for (const auto& v : views) {
    if (!names.empty() && std::find(names.begin(), names.end(), v.name) == names.end()) continue;
    if (v.image.empty()) continue;
    sensors.push_back(sensor::make_sensor(v, frame));
    images.push_back({sensors.back().get(), io::to_gray(io::read_image_linear(v.image, "auto"))});
    used.push_back(v.name);
  }
  if (images.empty()) throw Error("--from-shading: no view with an image (check --view)");
  auto describe = [&](const shadow::ShadingFit& f) {
    const Eigen::Vector3d& d = f.toward_sun;
    return nlohmann::json{{"toward_sun_frame", {d.x(), d.y(), d.z()}},
                          {"elevation_above_up_deg", std::asin(std::clamp(d.dot(up), -1.0, 1.0)) * 180 / M_PI},
                          {"t_score", f.score}, {"boundary_pairs", f.boundary_pairs}, {"mean_log_step", f.mean_step},
                          {"spread_deg", f.spread_deg}, {"directions_evaluated", f.evaluated}};
  };
  nlohmann::json out = {{"up", {up.x(), up.y(), up.z()}}, {"views", nlohmann::json::array()}};
  for (std::size_t i = 0; i < images.size(); ++i) {
    auto j = describe(shadow::sun_from_shading(scene, {images[i]}, up, options));
    j["name"] = used[i];
    out["views"].push_back(j);
  }
  out["all"] = describe(shadow::sun_from_shading(scene, images, up, options));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Prints where the sun is (JSON): topocentric azimuth (from north, clockwise) and elevation, geometric and\n"
      "apparent (refraction for --pressure and --temperature), and the direction toward it in the scene's frame.\n"
      "A sun below the horizon is reported as such. Examples:\n"
      "  umbra-sun --time 2003-10-17T12:30:30-07:00 --lat 39.742476 --lon -105.1786 --height 1830.14 \\\n"
      "      --pressure 820 --temperature 11 --delta-t 67\n"
      "  umbra-sun --views views.jsonl --frame frame.json        (each view's utc_time, at the frame's origin)",
      "umbra-sun"};
  std::string time_text, views_path, frame_path, pairs_path, mesh_path;
  std::optional<double> lat, lon;
  double height = 0;
  sun::SunOptions options;
  std::optional<double> delta_t;
  app.add_option("--time", time_text, "ISO 8601 with a time zone (Z, +02:00)");
  app.add_option("--lat", lat, "latitude, degrees (default: the frame's origin)");
  app.add_option("--lon", lon, "longitude, degrees");
  app.add_option("--height", height, "metres above the WGS84 ellipsoid");
  app.add_option("--pressure", options.pressure_mbar, "mbar")->check(CLI::Range(0.0, 1200.0));
  app.add_option("--temperature", options.temperature_c, "Celsius")->check(CLI::Range(-90.0, 60.0));
  app.add_option("--delta-t", delta_t, "TT - UT1 in seconds (default: from leap seconds and --dut1)");
  app.add_option("--dut1", options.dut1_s, "UT1 - UTC in seconds")->check(CLI::Range(-1.0, 1.0));
  app.add_option("--views", views_path, "views file: one line per view with a utc_time");
  app.add_option("--frame", frame_path, "the scene's frame file (enu): the direction in its axes");
  app.add_option("--from-shadows", pairs_path, "measure the sun from corner/shadow-tip pairs (JSON; needs --views, --mesh)");
  app.add_option("--mesh", mesh_path, "the model, for --from-shadows and --from-shading");
  bool from_shading = false;
  std::vector<std::string> shading_views;
  std::vector<double> up_given;
  shadow::ShadingOptions shading;
  app.add_flag("--from-shading", from_shading,
               "measure the sun from the images' light and shade (no shadow tips needed; needs --views, --mesh, --up)");
  app.add_option("--view", shading_views, "--from-shading: only these views (repeatable)");
  app.add_option("--up", up_given, "--from-shading: the scene's up (x y z; umbra-estimate-up), else the frame's")->expected(3);
  app.add_option("--step", shading.step, "--from-shading: one sample per step x step pixels")->check(CLI::Range(1, 64));
  return run_tool(app, argc, argv, [&] {
    options.delta_t_s = delta_t;
    std::optional<geo::Frame> frame;
    if (from_shading) {
      if (views_path.empty() || mesh_path.empty()) throw UsageError("--from-shading needs --views and --mesh");
      if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
      if (up_given.size() != 3 && !frame) throw UsageError("--from-shading needs --up or --frame");
      const Eigen::Vector3d up = up_given.size() == 3 ? Eigen::Vector3d(up_given[0], up_given[1], up_given[2]) : frame->up();
      std::cout << sun_from_shading_json(io::read_views(views_path), shading_views, mesh_path, frame, up, shading).dump(2)
                << '\n';
      return;
    }
    if (!pairs_path.empty()) {
      if (views_path.empty() || mesh_path.empty()) throw Error("--from-shadows needs --views and --mesh");
      if (!frame_path.empty()) frame = geo::Frame::read(frame_path);
      const auto views = io::read_views(views_path);
      nlohmann::json j = sun_from_shadows(pairs_path, views, mesh_path, frame);
      // Beside the measured sun, the one the views' time gives, where the frame knows north.
      if (frame && frame->kind() == geo::Frame::Kind::Enu) {
        for (const auto& v : views)
          if (v.utc_time) {
            const auto p = sun::sun_position(sun::parse_time(*v.utc_time), frame->origin(), options);
            const Eigen::Vector3d measured(j["toward_sun_frame"][0], j["toward_sun_frame"][1], j["toward_sun_frame"][2]);
            j["from_time"] = {{"view", v.name}, {"azimuth_deg", p.azimuth_deg},
                              {"apparent_elevation_deg", p.apparent_elevation_deg},
                              {"angle_to_measured_deg", std::acos(std::clamp(measured.dot(p.toward_sun_enu), -1.0, 1.0)) * 180 / M_PI}};
            break;
          }
      }
      std::cout << j.dump(2) << '\n';
      return;
    }
    if (!frame_path.empty()) {
      frame = geo::Frame::read(frame_path);
      if (!frame->georeferenced() || !frame->cartesian())
        fail(frame_path, "type", "the sun's direction needs a georeferenced frame (enu or ecef); a local frame has no "
                                 "north: measure the sun from shadows instead");
    }
    if (lat.has_value() != lon.has_value()) throw Error("--lat and --lon go together");
    geo::Geodetic place{0, 0, height};
    if (lat) {
      place = {*lat, *lon, height};
    } else if (frame && frame->kind() == geo::Frame::Kind::Enu) {
      place = frame->origin();
    } else {
      throw Error("give the place (--lat, --lon) or an enu frame (--frame)");
    }
    if (!views_path.empty()) {
      for (const auto& view : io::read_views(views_path)) {
        if (!view.utc_time) fail(views_path, view.name, "the view has no utc_time");
        const auto t = sun::parse_time(*view.utc_time);
        nlohmann::json j = sun_json(sun::sun_position(t, place, options), frame, place);
        j["name"] = view.name;
        j["utc"] = t.text();
        std::cout << j.dump() << '\n';
      }
      return;
    }
    if (time_text.empty()) throw Error("give --time or --views");
    const auto t = sun::parse_time(time_text);
    nlohmann::json j = sun_json(sun::sun_position(t, place, options), frame, place);
    j["utc"] = t.text();
    j["place"] = {{"lat", place.lat_deg}, {"lon", place.lon_deg}, {"h", place.h_m}};
    std::cout << j.dump(2) << '\n';
  });
}
