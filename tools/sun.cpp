// umbra-sun: where the sun is, from a UTC time and a place (sun/sun.hpp), or measured from shadow pairs
// (shadow/shadow_pairs.hpp) or from the images' light and shade (shadow/sun_from_shading.hpp).
#include <iostream>

#include "common/scene_options.hpp"
#include "common/tool_app.hpp"
#include "core/error.hpp"
#include "io/image.hpp"
#include "sensor/view_sensor.hpp"
#include "shadow/shadow_pairs.hpp"
#include "shadow/sun_from_shading.hpp"
#include "sun/sun.hpp"

using namespace umbra;

namespace {

nlohmann::json from_shadows(const cli::SceneOptions& scene, const std::string& pairs_path, const sun::SunOptions& options) {
  const auto frame = scene.read_frame();
  const auto views = scene.read_views();
  const auto loaded = scene.read_mesh();
  nlohmann::json j = shadow::sun_from_shadow_pairs(shadow::read_shadow_pairs(pairs_path, views, *loaded->scene, frame), frame);
  std::vector<std::optional<std::string>> times;
  std::vector<std::string> names;
  for (const auto& v : views) times.push_back(v.utc_time), names.push_back(v.name);
  const Eigen::Vector3d measured(j["toward_sun_frame"][0], j["toward_sun_frame"][1], j["toward_sun_frame"][2]);
  const auto beside = sun::time_based_sun_beside(measured, times, names, frame, options);
  if (!beside.is_null()) j["from_time"] = beside;
  return j;
}

nlohmann::json from_shading(const cli::SceneOptions& scene, const shadow::ShadingOptions& shading) {
  const auto frame = scene.read_frame();
  if (!scene.given_up() && !frame) throw UsageError("--from-shading needs --up or --frame");
  const auto loaded = scene.read_mesh();
  std::vector<std::unique_ptr<sensor::Sensor>> sensors;
  std::vector<shadow::ShadingImage> images;
  std::vector<std::string> names;
  for (const auto& v : scene.read_views()) {
    if (v.image.empty()) continue;
    sensors.push_back(sensor::make_sensor(v, frame));
    images.push_back({sensors.back().get(), io::to_gray(io::read_image_linear(v.image, "auto"))});
    names.push_back(v.name);
  }
  return shadow::sun_from_shading_report(*loaded->scene, images, names, scene.up_or_default(frame), shading);
}

}  // namespace

int main(int argc, char** argv) {
  cli::ToolApp app("umbra-sun",
                   "Prints where the sun is (JSON): topocentric azimuth (from north, clockwise) and elevation, geometric\n"
                   "and apparent (refraction for --pressure and --temperature), and the direction toward it in the scene's\n"
                   "frame; a sun below the horizon is reported as such. Or measures the sun from corner/shadow-tip pairs\n"
                   "(--from-shadows) or from the images' light and shade (--from-shading).");
  app.example("umbra-sun --time 2003-10-17T12:30:30-07:00 --lat 39.742476 --lon -105.1786 --height 1830.14 \\\n"
              "      --pressure 820 --temperature 11 --delta-t 67");
  app.example("umbra-sun --views demo-out/views.jsonl --mesh demo-out/mesh.ply --from-shading --up 0 0 1 --step 8");
  app.example("umbra-sun --from-shadows demo-out/scene/shadow-pairs.json --views demo-out/views.jsonl \\\n"
              "      --mesh demo-out/mesh.ply > demo-out/measured-sun.json");
  std::string time_text, pairs_path;
  std::optional<double> lat, lon, delta_t;
  double height = 0;
  sun::SunOptions options;
  cli::SceneOptions scene;
  shadow::ShadingOptions shading;
  bool shading_mode = false;
  auto* time = app.add_option("--time", time_text, "ISO 8601 with a time zone (Z, +02:00)");
  auto* lat_option = app.add_option("--lat", lat, "latitude, degrees (default: the frame's origin)")->check(cli::Range(-90.0, 90.0));
  auto* lon_option = app.add_option("--lon", lon, "longitude, degrees")->needs(lat_option)->check(cli::Range(-180.0, 360.0));
  lat_option->needs(lon_option);
  app.add_option("--height", height, "metres above the WGS84 ellipsoid")->needs(lat_option);
  app.add_option("--pressure", options.pressure_mbar, "mbar")->check(cli::Range(0.0, 1200.0));
  app.add_option("--temperature", options.temperature_c, "Celsius")->check(cli::Range(-90.0, 60.0));
  app.add_option("--delta-t", delta_t, "TT - UT1 in seconds (default: from leap seconds and --dut1)");
  app.add_option("--dut1", options.dut1_s, "UT1 - UTC in seconds")->check(cli::Range(-1.0, 1.0));
  scene.add_views(app, false, "views file: the sun at each view's utc_time; with --from-*, the views measured in");
  scene.add_frame(app, "the scene's frame file: the direction in its axes (enu), the place from its origin");
  scene.add_mesh(app, false, "the model, for --from-shadows and --from-shading");
  auto* shadows = app.add_option("--from-shadows", pairs_path, "measure the sun from corner/shadow-tip pairs (JSON)")
                      ;
  auto* shading_flag = app.add_flag("--from-shading", shading_mode, "measure the sun from the images' light and shade");
  scene.add_view(app, true, "--from-shading: only this view");
  scene.add_up(app, "--from-shading: the scene's up (x y z; umbra-estimate-up), else the frame's");
  app.add_option("--step", shading.step, "--from-shading: one sample per step x step pixels")->check(cli::Range(1, 64));
  for (auto* mode : {shadows, shading_flag}) mode->needs(scene.views)->needs(scene.mesh)->excludes(time)->excludes(lat_option);
  shadows->excludes(shading_flag);
  scene.mesh->needs(scene.views);
  return app.run(argc, argv, [&] {
    options.delta_t_s = delta_t;
    if (shading_mode || !pairs_path.empty()) {
      std::cout << (shading_mode ? from_shading(scene, shading) : from_shadows(scene, pairs_path, options)).dump(2) << '\n';
      return;
    }
    const auto frame = scene.read_frame();
    if (frame && (!frame->georeferenced() || !frame->cartesian()))
      fail(scene.frame_path, "type", "the sun's direction needs a georeferenced frame (enu or ecef); a local frame has no "
                                     "north: measure the sun from shadows instead");
    geo::Geodetic place{0, 0, height};
    if (lat) {
      place = {*lat, *lon, height};
    } else if (frame && frame->kind() == geo::Frame::Kind::Enu) {
      place = frame->origin();
    } else {
      throw UsageError("give the place (--lat, --lon) or an enu frame (--frame)");
    }
    if (!scene.views_path.empty()) {
      for (const auto& view : scene.read_views()) {
        if (!view.utc_time) fail(scene.views_path, view.name, "the view has no utc_time");
        sun::UtcTime t{};
        try {
          t = sun::parse_time(*view.utc_time);
        } catch (const Error& e) {
          fail(scene.views_path, view.name, std::string("utc_time: ") + e.what());
        }
        nlohmann::json j = sun::sun_report(sun::sun_position(t, place, options), place, frame);
        j["name"] = view.name;
        j["utc"] = t.text();
        cli::print_line(j);
      }
      return;
    }
    if (time_text.empty()) throw UsageError("give --time or --views");
    const auto t = sun::parse_time(time_text);
    nlohmann::json j = sun::sun_report(sun::sun_position(t, place, options), place, frame);
    j["utc"] = t.text();
    j["place"] = {{"lat", place.lat_deg}, {"lon", place.lon_deg}, {"h", place.h_m}};
    std::cout << j.dump(2) << '\n';
  });
}
