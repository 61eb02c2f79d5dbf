#include <catch2/catch.hpp>
#include <cmath>

#include "calibration/frame_sensor.hpp"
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
          "[calibration][slow]") {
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

TEST_CASE("a COLMAP camera as a frame sensor file: its rays within a small fraction of a pixel", "[calibration]") {
  const Rigid3 cam_from_world{Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0.5).normalized())),
                              {1.5, -0.4, 12}};
  for (const auto& cam : {camera::Camera(camera::Model::Pinhole, 640, 480, {520, 515, 322, 236}),
                          camera::Camera(camera::Model::OpenCV, 640, 480, {500, 505, 318, 243, -0.28, 0.09, 0.001, -0.0012}),
                          camera::Camera(camera::Model::SimpleRadial, 800, 600, {700, 401, 297, 0.05})}) {
    const auto fit = calibration::frame_sensor_from_camera(cam, cam_from_world);
    INFO(cam.info().name << ": " << fit.max_error_px << " px at most, " << fit.rms_error_px << " rms");
    CHECK(fit.max_error_px < 0.02);
    // Through the views file and back, a point projects where the camera puts it.
    const auto view = fit.view("v", "");
    CHECK(view.width() == cam.width());
    CHECK(view.height() == cam.height());
    const auto s = sensor::make_sensor(view, std::nullopt);
    const Eigen::Vector3d x = cam_from_world.inverse() * Eigen::Vector3d(0.7, -0.5, 6);
    const auto expected = cam.project(cam_from_world * x);
    const auto p = s->project(x);
    REQUIRE(p);
    CHECK((*p - *expected).norm() < 0.02);
  }
}
