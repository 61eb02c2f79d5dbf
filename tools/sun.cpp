// umbra-sun: where the sun is, from a UTC time and a place, in azimuth/elevation and in the scene's frame.
#include <iostream>

#include "core/error.hpp"
#include "core/tool.hpp"
#include "geo/frame.hpp"
#include "io/views.hpp"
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
  std::string time_text, views_path, frame_path;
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
  return run_tool(app, argc, argv, [&] {
    options.delta_t_s = delta_t;
    std::optional<geo::Frame> frame;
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
