#include "plan/orbit_passes.hpp"

#include <cmath>

#include "core/error.hpp"
#include "platform/platform_file.hpp"
#include "sensor/view_sensor.hpp"

namespace umbra::plan {

namespace {

nlohmann::json over(const geo::Geodetic& g) { return {{"lat", g.lat_deg}, {"lon", g.lon_deg}}; }

io::View pass_view(const std::string& name, const std::string& sensor_path, nlohmann::json platform, int lines,
                   double roll_deg, const geo::Geodetic& over_point, const Eigen::Vector3d& target, const std::string& where) {
  platform["over"] = over(over_point);
  platform["pointing"]["roll_deg"] = roll_deg;
  const nlohmann::json camera = {{"model", "SENSOR"}, {"sensor", sensor_path}, {"platform", platform}, {"lines", lines},
                                 {"centre_on", {target.x(), target.y(), target.z()}}};
  return io::view_from_json({{"name", name}, {"image", ""}, {"camera", camera}}, where);
}

// Where the image's centre ray meets the target's level, in the frame; nothing when the view cannot be made.
std::optional<Eigen::Vector3d> centre_on_ground(const io::View& view, const Eigen::Vector3d& target, const geo::Frame& frame) {
  try {
    const auto sensor = sensor::make_sensor(view, frame);
    const auto ray = sensor->ray({0.5 * sensor->width(), 0.5 * sensor->height()});
    if (!ray || std::abs(ray->direction.z()) < 1e-6) return std::nullopt;
    return ray->origin + (target.z() - ray->origin.z()) / ray->direction.z() * ray->direction;
  } catch (const Error&) {
    return std::nullopt;  // centre_on found no time at which the line sees the target
  }
}

// The orbit's ground-track direction at the target, in the frame's horizontal (unit, east-north-up).
Eigen::Vector3d track_direction(const nlohmann::json& platform, const std::string& where, const geo::Frame& frame,
                                const geo::Geodetic& target) {
  nlohmann::json p = platform;
  p["over"] = over(target);
  const auto orbit = platform::platform_from_json(p, where, frame).nominal;
  const auto a = orbit->pose(-0.5), b = orbit->pose(0.5);
  if (!a || !b) throw Error(where + ": the orbit has no position about its pass over the target");
  Eigen::Vector3d d = frame.local_from_ecef(b->position) - frame.local_from_ecef(a->position);
  d.z() = 0;
  return d.normalized();
}

}  // namespace

std::vector<io::View> orbit_passes(const std::string& name, const std::string& sensor_path, const nlohmann::json& platform,
                                   const std::string& where, int lines, const std::vector<double>& rolls_deg,
                                   const Eigen::Vector3d& target, const geo::Frame& frame) {
  if (!platform.is_object() || platform.value("type", "") != "orbit") throw Error(where + ": orbit passes need an orbit platform");
  if (platform.contains("pointing") && platform["pointing"].contains("roll_deg"))
    throw Error(where + ": pointing.roll_deg is set; each pass sets its roll itself");
  if (!platform.contains("altitude_m") || !platform["altitude_m"].is_number()) throw Error(where + ": altitude_m: missing");
  const double altitude = platform["altitude_m"].get<double>();
  const geo::Geodetic target_g = frame.geodetic_from_local(target);
  const Eigen::Vector3d track = track_direction(platform, where, frame, target_g);
  const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(track);  // left of the track
  std::vector<io::View> out;
  for (std::size_t k = 0; k < rolls_deg.size(); ++k) {
    const std::string view_name = name + "-pass-" + std::to_string(k + 1);
    // First guess: a track off the target by altitude x tan(roll), on the side the roll looks away from; then the
    // track moved across by what the image's centre still misses (the Earth turns under the orbit), a few times.
    const double guess = altitude * std::tan(rolls_deg[k] * M_PI / 180);
    std::optional<io::View> found;
    for (const double sign : {1.0, -1.0}) {
      double shift = sign * guess, miss = INFINITY;
      io::View view;
      for (int i = 0; i < 12 && std::abs(miss) > 0.05; ++i) {
        view = pass_view(view_name, sensor_path, platform, lines, rolls_deg[k],
                         frame.geodetic_from_local(target + shift * side), target, where);
        const auto centre = centre_on_ground(view, target, frame);
        if (!centre) break;
        miss = (target - *centre).dot(side);
        if (std::abs(miss) > 0.5 * std::abs(guess) + 5000) break;  // the other side
        shift += miss;
      }
      if (std::abs(miss) <= 0.05) {
        found = view;
        break;
      }
    }
    if (!found)
      throw Error(where + ": pass " + std::to_string(k + 1) + " (roll " + std::to_string(rolls_deg[k]) +
                  " degrees): no track found whose image centre lands on the target");
    out.push_back(*found);
  }
  return out;
}

}  // namespace umbra::plan
