// Sensors that do not exist yet: what a pushbroom pixel costs (ray, project), the fitted RPC's error against grid
// density and fit time (ideal and jittered), and the time of a 1000-line item buffer against a pinhole's.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "platform/platform_errors.hpp"
#include "platform/platform_file.hpp"
#include "raycast/item_buffer.hpp"
#include "sensor/platform_sensor.hpp"
#include "sensor/rpc_fit.hpp"

namespace umbra::bench {

void bench_solvers(const camera::RpcCamera& rpc);  // bench_solvers.cpp

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

sensor::PlatformSensor satellite(const geo::Frame& frame, bool jitter) {
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 18000, "line_period_ms": 0.074,
                      "arrays": [{"detectors": 1000, "pitch_um": 13}]})"), "bench");
  const auto orbit = platform::platform_from_json(
      json::parse(R"({"type": "orbit", "altitude_m": 694000, "inclination_deg": 98.2, "pointing": {"pitch_deg": -10}})"),
      "bench", frame);
  const Rigid3 to_scene = *geo::rigid_between(geo::Frame::ecef(), frame);
  const double t = *sensor::time_seeing(fp, *orbit.nominal, to_scene, Eigen::Vector3d::Zero(), -120, 120);
  std::shared_ptr<const platform::Trajectory> trajectory = orbit.nominal;
  if (jitter) {
    platform::PlatformErrors errors;
    errors.roll.sinusoids = {{1.0, 50, 0}};  // about 1.4 px at 50 Hz
    trajectory = std::make_shared<platform::PerturbedTrajectory>(orbit.nominal, errors, t - 1, t + 1);
  }
  return sensor::PlatformSensor(fp, trajectory, to_scene, 1000, t - 0.037);
}

void bench_ray_project(const sensor::PlatformSensor& s) {
  const int n = 20000;
  std::vector<Eigen::Vector3d> points;
  auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) {
    const auto ray = s.ray({(i * 37 % 1000) + 0.3, (i * 53 % 1000) + 0.7});
    points.push_back(ray->origin + (ray->origin.z() / -ray->direction.z()) * ray->direction);
  }
  const double ray_s = since(t0);
  t0 = Clock::now();
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const auto p = s.project(points[std::size_t(i)]);
    worst = std::max(worst, p ? (*p - Eigen::Vector2d((i * 37 % 1000) + 0.3, (i * 53 % 1000) + 0.7)).norm() : INFINITY);
  }
  const double project_s = since(t0);
  std::cout << json{{"bench", "pushbroom_ray_project"}, {"ray_us", 1e6 * ray_s / n}, {"project_us", 1e6 * project_s / n},
                    {"round_trip_max_px", worst}}.dump() << std::endl;
}

void bench_rpc_fit(const sensor::PlatformSensor& s, const geo::Frame& frame, const char* name) {
  for (const int grid : {5, 8, 11, 15, 25})
    for (const int heights : {4, 5, 7}) {
      sensor::RpcFitOptions o;
      o.grid = grid;
      o.heights = heights;
      o.min_height_m = 40;
      o.max_height_m = 250;
      const auto fit = sensor::fit_rpc(s, frame, o);
      std::cout << json{{"bench", "rpc_fit"}, {"sensor", name}, {"grid", grid}, {"heights", heights},
                        {"points", fit.points}, {"check_max_px", fit.check_max_px}, {"check_rms_px", fit.check_rms_px},
                        {"denominators", fit.denominators}, {"seconds", fit.seconds}}.dump() << std::endl;
    }
}

}  // namespace

void bench_pushbroom(const raycast::Scene& scene) {
  const auto frame = geo::Frame::enu({29.97917, 31.13417, 60});
  const auto ideal = satellite(frame, false);
  bench_ray_project(ideal);
  bench_rpc_fit(ideal, frame, "ideal");
  bench_rpc_fit(satellite(frame, true), frame, "roll jitter 1 urad at 50 Hz");
  sensor::RpcFitOptions fit;
  fit.heights = 5;
  fit.min_height_m = 40;
  fit.max_height_m = 250;
  bench_solvers(camera::RpcCamera(sensor::fit_rpc(ideal, frame, fit).rpc, ideal.width(), ideal.height()));
  // A 1000-line airborne image of the built scene against a pinhole of the same size.
  const auto fp = camera::FocalPlane::from_json(
      json::parse(R"({"type": "pushbroom", "focal_length_mm": 20, "line_period_ms": 4,
                      "arrays": [{"detectors": 1000, "pitch_um": 20}]})"), "bench");
  const auto [lo, hi] = scene.mesh().bounds();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double height = 2 * (hi - lo).norm();
  auto flight = std::make_shared<platform::FlightLine>(Eigen::Vector3d(centre.x(), centre.y(), hi.z() + height),
                                                       Eigen::Vector3d(0, height * 0.001 / 0.004, 0),
                                                       Eigen::Vector3d::UnitZ(), platform::Pointing{});
  const sensor::PlatformSensor airborne(fp, flight, Rigid3{}, 1000, -2);
  const Rigid3 down{Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),
                    -(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())) *
                      Eigen::Vector3d(centre.x(), centre.y(), hi.z() + height))};
  const sensor::CentralSensor pinhole(camera::Camera(camera::Model::SimplePinhole, 1000, 1000, {1000, 500, 500}), down);
  auto t0 = Clock::now();
  const auto a = raycast::render_item_buffer(scene, airborne);
  const double pushbroom_s = since(t0);
  t0 = Clock::now();
  const auto b = raycast::render_item_buffer(scene, pinhole);
  const double pinhole_s = since(t0);
  std::cout << json{{"bench", "pushbroom_item_buffer_1000_lines"}, {"pushbroom_s", pushbroom_s}, {"pinhole_s", pinhole_s},
                    {"ratio", pushbroom_s / pinhole_s}, {"rays", a.rays + b.rays}}.dump() << std::endl;
}

}  // namespace umbra::bench
