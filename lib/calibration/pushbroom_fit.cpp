#include "calibration/pushbroom_fit.hpp"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "core/error.hpp"
#include "platform/platform_file.hpp"
#include "sensor/platform_sensor.hpp"
#include "sensor/ray_height.hpp"

namespace umbra::calibration {

using nlohmann::json;

namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kTimeSearchS = 120;
enum Parameter { kRoll, kPitch, kYaw, kLogFocal, kPeriodMs, kStartS, kCentreXmm, kRollRate, kPitchRate, kYawRate,
                 kParameters };

struct Correspondence {
  Eigen::Vector2d pixel;
  Eigen::Vector3d point;  // scene frame
};

// What stays fixed while the solver moves the parameters.
struct Geometry {
  const geo::Frame* frame;
  Rigid3 to_scene;
  PushbroomFitOptions options;
  geo::Geodetic over;
  bool ascending;
  int width, lines;
  double pixel_angle = 0;  // of the starting values: a fixed scale, or shrinking the focal length would shrink the residuals
  // The angles the solver moves are those at the acquisition's middle, and their rates are changes over its span,
  // so that rates and angles do not trade against each other (the platform file holds angles at t = 0 and rates).
  double t_mid = 0, span = 1;
};

std::vector<Correspondence> correspondences(const sensor::Sensor& target, const geo::Frame& frame, int grid,
                                            int heights, double h_lo, double h_hi, double shift) {
  std::vector<Correspondence> out;
  for (int k = 0; k < heights; ++k) {
    const double h = h_lo + (h_hi - h_lo) * (k + shift) / (heights - 1 + 2 * shift);
    for (int j = 0; j < grid; ++j)
      for (int i = 0; i < grid; ++i) {
        const Eigen::Vector2d pixel(target.width() * (i + 0.5 + shift) / (grid + 2 * shift),
                                    target.height() * (j + 0.5 + shift) / (grid + 2 * shift));
        const auto ray = target.ray(pixel);
        if (!ray) continue;
        if (const auto x = sensor::point_at_height(*ray, frame, h)) out.push_back({pixel, *x});
      }
  }
  return out;
}

json sensor_json(const double* p, const Geometry& g) {
  return {{"type", "pushbroom"},
          {"about", "fitted by umbra-fit-sensor"},
          {"focal_length_mm", std::exp(p[kLogFocal])},
          {"line_period_ms", p[kPeriodMs]},
          {"arrays", json::array({{{"detectors", g.width}, {"pitch_um", g.options.pitch_um},
                                   {"centre_mm", {p[kCentreXmm], 0.0}}}})}};
}

json platform_json(const double* p, const Geometry& g) {
  return {{"type", "orbit"},
          {"altitude_m", g.options.altitude_m},
          {"inclination_deg", g.options.inclination_deg},
          {"over", {{"lat", g.over.lat_deg}, {"lon", g.over.lon_deg}}},
          {"direction", g.ascending ? "ascending" : "descending"},
          {"pointing", {{"roll_deg", p[kRoll] - p[kRollRate] / g.span * g.t_mid},
                        {"pitch_deg", p[kPitch] - p[kPitchRate] / g.span * g.t_mid},
                        {"yaw_deg", p[kYaw] - p[kYawRate] / g.span * g.t_mid},
                        {"roll_rate_deg_s", p[kRollRate] / g.span}, {"pitch_rate_deg_s", p[kPitchRate] / g.span},
                        {"yaw_rate_deg_s", p[kYawRate] / g.span}}}};
}

std::unique_ptr<sensor::PlatformSensor> build(const double* p, const Geometry& g, double start_s) {
  try {
    const auto focal_plane = camera::FocalPlane::from_json(sensor_json(p, g), "fit");
    const auto platform = platform::platform_from_json(platform_json(p, g), "fit", *g.frame);
    return std::make_unique<sensor::PlatformSensor>(focal_plane, platform.nominal, g.to_scene, g.lines, start_s);
  } catch (const Error&) {
    return nullptr;  // parameters the files refuse: the solver steps back
  }
}

// Per point: its offset from the fitted sensor's ray through the target's pixel, in pixels (of the starting
// sensor) at the point's range, along the focal plane's axes.
bool ray_residuals(const sensor::PlatformSensor& s, const Geometry& g, const std::vector<Correspondence>& points,
                   double* out) {
  const double pixel_angle = g.pixel_angle;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto ray = s.ray(points[i].pixel);
    const auto pose = s.scene_from_sensor(s.time_of_row(points[i].pixel.y()));
    if (!ray || !pose) return false;
    const Eigen::Vector3d d = points[i].point - ray->origin;
    const double along = d.dot(ray->direction);
    const Eigen::Vector3d miss = d - along * ray->direction;
    const double footprint = along * pixel_angle;
    out[2 * i] = miss.dot(pose->rotation * Eigen::Vector3d::UnitX()) / footprint;
    out[2 * i + 1] = miss.dot(pose->rotation * Eigen::Vector3d::UnitY()) / footprint;
  }
  return true;
}

struct FitCost {
  const Geometry* geometry;
  const std::vector<Correspondence>* points;
  bool operator()(double const* const* p, double* residuals) const {
    const auto s = build(p[0], *geometry, p[0][kStartS]);
    return s && ray_residuals(*s, *geometry, *points, residuals);
  }
};

double rms(const std::vector<double>& r) {
  double sum = 0;
  for (double v : r) sum += v * v;
  return std::sqrt(sum / double(r.size() / 2));
}

// Starting values: the orbit above the point the target's central ray looks back toward, pointed at the scene's
// centre, the focal length from the target's ground sample distance, the line period and start from the times
// the first and last rows' ground points are seen.
std::optional<std::array<double, kParameters>> initial_values(const sensor::Sensor& target, Geometry& g,
                                                              double yaw_deg, double mid_height) {
  const auto centre_ray = target.ray({0.5 * g.width, 0.5 * g.lines});
  if (!centre_ray) return std::nullopt;
  const auto x0 = sensor::point_at_height(*centre_ray, *g.frame, mid_height);
  if (!x0) return std::nullopt;
  const auto s0 = sensor::point_at_height({*x0, -centre_ray->direction}, *g.frame, g.options.altitude_m);
  if (!s0) return std::nullopt;
  const auto over = g.frame->geodetic_from_local(*s0);
  g.over = {over.lat_deg, over.lon_deg, 0};
  std::array<double, kParameters> p{0, 0, yaw_deg, 0, 0.1, 0, 0, 0, 0, 0};
  p[kLogFocal] = std::log(1000.0);
  auto flat = build(p.data(), g, 0);
  if (!flat) return std::nullopt;
  // Boresight = Rz(yaw)·Ry(pitch)·Rx(roll)·z = Rz(yaw)·(cos r sin p, -sin r, cos r cos p) in the track frame.
  const auto track = flat->scene_from_sensor(0);
  const Eigen::Matrix3d scene_from_track =
      track->rotation.toRotationMatrix() * camera::FocalPlane::from_json(sensor_json(p.data(), g), "fit")
                                               .body_from_sensor().toRotationMatrix().transpose() *
      Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose();
  const Eigen::Vector3d v = (Eigen::AngleAxisd(-yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                             (scene_from_track.transpose() * (*x0 - *s0).normalized()));
  p[kRoll] = -std::asin(std::clamp(v.y(), -1.0, 1.0)) / kDeg;
  p[kPitch] = std::atan2(v.x(), v.z()) / kDeg;
  // Ground sample distance across the line, perpendicular to the line of sight.
  const auto a = target.ray({0.5 * g.width - 0.5, 0.5 * g.lines}), b = target.ray({0.5 * g.width + 0.5, 0.5 * g.lines});
  if (!a || !b) return std::nullopt;
  const Eigen::Vector3d n = centre_ray->direction;
  auto on_plane = [&](const sensor::WorldRay& r) { return r.origin + (*x0 - r.origin).dot(n) / r.direction.dot(n) * r.direction; };
  const double gsd = (on_plane(*a) - on_plane(*b)).norm();
  p[kLogFocal] = std::log(g.options.pitch_um * 1e-3 * (*s0 - *x0).norm() / gsd);
  g.pixel_angle = gsd / (*s0 - *x0).norm();
  const auto pointed = build(p.data(), g, 0);
  if (!pointed) return std::nullopt;
  const auto first_ray = target.ray({0.5 * g.width, 0.5}), last_ray = target.ray({0.5 * g.width, g.lines - 0.5});
  if (!first_ray || !last_ray) return std::nullopt;
  const auto xa = sensor::point_at_height(*first_ray, *g.frame, mid_height);
  const auto xb = sensor::point_at_height(*last_ray, *g.frame, mid_height);
  if (!xa || !xb) return std::nullopt;
  const auto fp = camera::FocalPlane::from_json(sensor_json(p.data(), g), "fit");
  const auto platform = platform::platform_from_json(platform_json(p.data(), g), "fit", *g.frame);
  const auto ta = sensor::time_seeing(fp, *platform.nominal, g.to_scene, *xa, -kTimeSearchS, kTimeSearchS);
  const auto tb = sensor::time_seeing(fp, *platform.nominal, g.to_scene, *xb, -kTimeSearchS, kTimeSearchS);
  if (!ta || !tb || !(*tb > *ta)) return std::nullopt;  // rows run against this pass's motion
  const double period_s = (*tb - *ta) / (g.lines - 1);
  p[kPeriodMs] = period_s * 1e3;
  p[kStartS] = *ta - 0.5 * period_s;
  // The pointing found above holds at t = 0; the angles the solver moves are those at the middle (the same, with
  // no rates yet).
  g.t_mid = p[kStartS] + 0.5 * g.lines * period_s;
  g.span = g.lines * period_s;
  return p;
}

struct Attempt {
  std::array<double, kParameters> p;
  Geometry geometry;
  double initial_rms = INFINITY, rms = INFINITY;
  ceres::Solver::Summary summary;
};

std::optional<Attempt> attempt(const sensor::Sensor& target, Geometry g, double yaw_deg,
                               const std::vector<Correspondence>& points, const PushbroomFitOptions& o) {
  const auto start = initial_values(target, g, yaw_deg, 0.5 * (o.min_height_m + o.max_height_m));
  if (!start) return std::nullopt;
  Attempt a{*start, g, INFINITY, INFINITY, {}};
  std::vector<double> residuals(2 * points.size());
  {
    const auto s = build(a.p.data(), a.geometry, a.p[kStartS]);
    if (!s || !ray_residuals(*s, a.geometry, points, residuals.data())) return std::nullopt;
    a.initial_rms = rms(residuals);
  }
  ceres::Problem problem;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<FitCost, ceres::CENTRAL>(new FitCost{&a.geometry, &points});
  cost->AddParameterBlock(kParameters);
  cost->SetNumResiduals(int(residuals.size()));
  problem.AddResidualBlock(cost, nullptr, a.p.data());
  // Three pairs move the image alike to first order: roll and the detector line's offset, pitch and the start
  // time, a pitch rate and the line period. One of each is held: the offset, the start, the pitch rate.
  problem.SetManifold(a.p.data(), new ceres::SubsetManifold(kParameters, {kCentreXmm, kStartS, kPitchRate}));
  ceres::Solver::Options solver;
  solver.max_num_iterations = o.max_iterations;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.function_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-14;
  solver.gradient_tolerance = 1e-16;
  solver.logging_type = ceres::SILENT;
  ceres::Solve(solver, &problem, &a.summary);
  const auto s = build(a.p.data(), a.geometry, a.p[kStartS]);
  if (!s || !ray_residuals(*s, a.geometry, points, residuals.data())) return std::nullopt;
  a.rms = rms(residuals);
  return a;
}

}  // namespace

json PushbroomFit::report() const {
  return {{"direction", direction}, {"mirrored", mirrored}, {"width", width}, {"lines", lines},
          {"start_time_s", start_time_s}, {"initial_rms_px", initial_rms_px}, {"rms_px", rms_px},
          {"check_rms_px", check_rms_px}, {"check_max_px", check_max_px}, {"check_points", check_points},
          {"iterations", iterations}, {"converged", converged}, {"termination", termination},
          {"seconds", seconds}, {"attempts", attempts}, {"sensor", sensor}, {"platform", platform}};
}

io::View PushbroomFit::view(const std::string& name, const std::string& image) const {
  const json camera = {{"model", "SENSOR"}, {"sensor", sensor}, {"platform", platform}, {"lines", lines},
                       {"start_time_s", start_time_s}};
  return io::view_from_json({{"name", name}, {"image", image}, {"camera", camera}}, "fitted sensor of " + name);
}

PushbroomFit fit_pushbroom(const sensor::Sensor& target, const geo::Frame& frame, const PushbroomFitOptions& o) {
  const auto clock = std::chrono::steady_clock::now();
  if (frame.kind() != geo::Frame::Kind::Enu) throw Error("pushbroom fit: the scene's frame must be an ENU frame");
  if (!(o.max_height_m > o.min_height_m)) throw Error("pushbroom fit: the height range is empty");
  const auto points = correspondences(target, frame, o.grid, o.heights, o.min_height_m, o.max_height_m, 0);
  if (points.size() < 20) throw Error("pushbroom fit: the target has too few rays over the height range");
  Geometry g{&frame, *geo::rigid_between(geo::Frame::ecef(), frame), o, {}, false, target.width(), target.height()};
  std::optional<Attempt> best;
  json attempts = json::array();
  for (const bool ascending : {false, true})
    for (const double yaw : {0.0, 180.0}) {
      g.ascending = ascending;
      auto a = attempt(target, g, yaw, points, o);
      json tried = {{"direction", ascending ? "ascending" : "descending"}, {"mirrored", yaw != 0}};
      if (a) tried["initial_rms_px"] = a->initial_rms, tried["rms_px"] = a->rms;
      else tried["result"] = "no starting values (the rows run against this pass)";
      attempts.push_back(tried);
      if (a && (!best || a->rms < best->rms)) best = std::move(a);
    }
  if (!best) throw Error("pushbroom fit: no pass direction images the target's rows in order");
  PushbroomFit fit;
  fit.attempts = attempts;
  fit.sensor = sensor_json(best->p.data(), best->geometry);
  fit.platform = platform_json(best->p.data(), best->geometry);
  fit.width = target.width();
  fit.lines = target.height();
  fit.start_time_s = best->p[kStartS];
  fit.direction = best->geometry.ascending ? "ascending" : "descending";
  fit.mirrored = std::abs(std::remainder(best->p[kYaw], 360.0)) > 90;
  fit.initial_rms_px = best->initial_rms;
  fit.rms_px = best->rms;
  fit.iterations = int(best->summary.iterations.size());
  fit.converged = best->summary.termination_type == ceres::CONVERGENCE;
  fit.termination = best->summary.BriefReport();
  // The exact check: projections of points the target sees at other pixels and heights.
  const auto fitted = build(best->p.data(), best->geometry, fit.start_time_s);
  const auto check = correspondences(target, frame, o.check_grid, o.check_heights, o.min_height_m, o.max_height_m, 0.5);
  double sum = 0;
  for (const auto& c : check) {
    const auto p = fitted->project(c.point);
    const double e = p ? (*p - c.pixel).norm() : INFINITY;
    sum += e * e;
    fit.check_max_px = std::max(fit.check_max_px, e);
  }
  fit.check_points = check.size();
  fit.check_rms_px = check.empty() ? NAN : std::sqrt(sum / double(check.size()));
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock).count();
  return fit;
}

}  // namespace umbra::calibration
