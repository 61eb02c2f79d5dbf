#include <catch2/catch.hpp>
#include <cmath>

#include "calibration/pushbroom_fit.hpp"
#include "platform/platform_file.hpp"
#include "sensor/platform_sensor.hpp"
#include "sensor/view_sensor.hpp"

using namespace umbra;
using nlohmann::json;

namespace {

// A satellite pushbroom with known figures, seen as a target the fit knows nothing about.
sensor::PlatformSensor known_sensor(const geo::Frame& frame) {
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 12905, "line_period_ms": 0.1,
                      "arrays": [{"detectors": 900, "pitch_um": 13, "centre_mm": [0.4, 0]}]})"), "known.json");
  const auto platform = platform::platform_from_json(
      json::parse(R"({"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2, "over": {"lat": 29.9, "lon": 31.2},
                      "direction": "descending", "pointing": {"roll_deg": 1.5, "pitch_deg": -6, "yaw_deg": 2}})"),
      "known-orbit.json", frame);
  const Rigid3 to_scene = *geo::rigid_between(geo::Frame::ecef(), frame);
  const auto t = sensor::time_seeing(fp, *platform.nominal, to_scene, Eigen::Vector3d::Zero(), -200, 200);
  REQUIRE(t);
  return sensor::PlatformSensor(fp, platform.nominal, to_scene, 800, *t - 0.04);
}

}  // namespace

TEST_CASE("a physical pushbroom fitted to a known one: sub-millipixel with its orbit, well under a pixel without",
          "[calibration]") {
  const auto frame = geo::Frame::enu({29.97917, 31.13417, 60});
  const auto target = known_sensor(frame);
  calibration::PushbroomFitOptions options;
  options.altitude_m = 694000;
  options.pitch_um = 13;
  options.min_height_m = 40;
  options.max_height_m = 250;
  const auto fit = calibration::fit_pushbroom(target, frame, options);
  INFO(fit.report().dump());
  CHECK(fit.direction == "descending");
  CHECK_FALSE(fit.mirrored);
  CHECK(fit.check_max_px < 0.001);
  CHECK(fit.sensor["focal_length_mm"].get<double>() == Approx(12905).epsilon(0.01));
  // The fitted view renders like any other: its sensor projects the target's points where the target does.
  const auto view = fit.view("fitted", "");
  const auto fitted = sensor::make_sensor(view, frame);
  const auto ray = target.ray({300.5, 200.5});
  const Eigen::Vector3d x = ray->origin + (ray->origin.z() / -ray->direction.z()) * ray->direction;
  const auto p = fitted->project(x);
  REQUIRE(p);
  CHECK((*p - Eigen::Vector2d(300.5, 200.5)).norm() < 0.01);

  options.altitude_m = 770000;  // a wrong altitude: a longer lens farther away sees nearly the same
  const auto wrong = calibration::fit_pushbroom(target, frame, options);
  INFO(wrong.report().dump());
  CHECK(wrong.check_max_px < 0.05);  // the rays' convergence over the relief tells the distance only a little
}
