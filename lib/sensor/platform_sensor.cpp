#include "sensor/platform_sensor.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace umbra::sensor {

namespace {

constexpr int kMaxNewtonIterations = 50;
constexpr double kStepTolerancePx = 1e-10;
constexpr double kResidualTolerancePx = 1e-6;
constexpr double kDerivativeStepPx = 1e-3;

std::optional<Rigid3> sensor_pose(const camera::FocalPlane& fp, const platform::Trajectory& trajectory,
                                  const Rigid3& scene_from_platform, double t) {
  const auto p = trajectory.pose(t);
  if (!p) return std::nullopt;
  return Rigid3{(scene_from_platform.rotation * p->world_from_body * fp.body_from_sensor()).normalized(),
                scene_from_platform * p->position};
}

std::optional<Eigen::Vector2d> ideal_image(const camera::FocalPlane& fp, const Rigid3& scene_from_sensor,
                                           const Eigen::Vector3d& x_world) {
  return fp.ideal_of_direction(scene_from_sensor.inverse() * x_world);
}

}  // namespace

const char* ProjectionReport::status_name() const {
  switch (status) {
    case Status::Imaged: return "imaged";
    case Status::NotImaged: return "not imaged";
    case Status::NotUnique: return "imaged more than once";
    case Status::NoConvergence: return "no convergence";
  }
  return "?";
}

PlatformSensor::PlatformSensor(camera::FocalPlane focal_plane, std::shared_ptr<const platform::Trajectory> trajectory,
                               const Rigid3& scene_from_platform, int lines, double start_time_s)
    : focal_plane_(std::move(focal_plane)), trajectory_(std::move(trajectory)),
      scene_from_platform_(scene_from_platform), lines_(lines), start_time_s_(start_time_s) {
  if (focal_plane_.layout() == camera::FocalPlane::Layout::Area) lines_ = focal_plane_.area_rows();
  if (lines_ < 1) throw Error("platform sensor: the image needs at least one line");
  if (!std::isfinite(start_time_s_)) throw Error("platform sensor: the start time must be finite");
  if (focal_plane_.bands().size() > 1) throw Error("platform sensor: choose one band of the sensor");
}

std::optional<Rigid3> PlatformSensor::scene_from_sensor(double t) const {
  return sensor_pose(focal_plane_, *trajectory_, scene_from_platform_, t);
}

std::optional<WorldRay> PlatformSensor::ray(const Eigen::Vector2d& pixel) const {
  if (!(pixel.y() >= 0 && pixel.y() <= lines_)) return std::nullopt;
  const auto point = focal_plane_.detector_point(pixel);
  if (!point) return std::nullopt;
  const auto pose = scene_from_sensor(time_of_row(pixel.y()));
  if (!pose) return std::nullopt;
  return ray_through(*pose, *point);
}

Eigen::Matrix2d PlatformSensor::footprint_on_plane(const Eigen::Vector2d& pixel, const Eigen::Vector3d& x,
                                                   const Eigen::Vector3d& normal, const Eigen::Vector3d& u,
                                                   const Eigen::Vector3d& v, double) const {
  constexpr double step = 0.25;  // pixels, as footprint_from_rays
  const Eigen::Matrix2d none = Eigen::Matrix2d::Constant(NAN);
  const Eigen::Vector2d below = pixel + Eigen::Vector2d(0, step), beside = below + Eigen::Vector2d(step, 0);
  if (!(below.y() >= 0 && below.y() <= lines_)) return none;  // past the last line, as ray() there
  const auto pose = scene_from_sensor(time_of_row(below.y()));
  const auto at_below = focal_plane_.detector_point(below), at_beside = focal_plane_.detector_point(beside);
  if (!pose || !at_below || !at_beside) return none;
  const auto hit_below = on_plane(ray_through(*pose, *at_below), x, normal);
  const auto hit_beside = on_plane(ray_through(*pose, *at_beside), x, normal);
  if (!hit_below || !hit_beside) return none;
  const Eigen::Vector3d across = *hit_beside - *hit_below, down = *hit_below - x;
  Eigen::Matrix2d f;
  f << across.dot(u) / step, down.dot(u) / step, across.dot(v) / step, down.dot(v) / step;
  return f;
}

PlatformSensor::Residual PlatformSensor::residual(const Eigen::Vector3d& x_world, int array,
                                                  const Eigen::Vector2d& pixel) const {
  const auto pose = scene_from_sensor(time_of_row(pixel.y()));
  if (!pose) return {};
  const auto q = ideal_image(focal_plane_, *pose, x_world);
  if (!q) return {};
  return {focal_plane_.ideal(focal_plane_.point_on(array, pixel)) - *q, true};
}

// Rows near which the line `array` crosses the point's image: sign changes of the along-track miss, sampled
// over the image (with the column the point's image has at each row).
std::vector<double> PlatformSensor::along_track_roots(const Eigen::Vector3d& x_world, int array) const {
  // The scan reaches past the image's ends: the errors can put a point imaged on the first rows where the
  // nominal miss changes sign just before them.
  const int samples = std::clamp(lines_ / 4, 16, 512);
  const double margin = 8 + 0.05 * lines_, first = -margin, span = lines_ + 2 * margin;
  std::vector<double> roots;
  double previous_row = NAN, previous_miss = NAN;
  for (int k = 0; k <= samples; ++k) {
    const double row = first + span * k / samples;
    double miss = NAN;
    if (const auto pose = scene_from_sensor(time_of_row(row)))
      if (const auto q = ideal_image(focal_plane_, *pose, x_world)) {
        const double column = focal_plane_.nominal_pixel(array, *q).x();
        miss = focal_plane_.ideal(focal_plane_.point_on(array, {column, row})).y() - q->y();
      }
    if (std::isfinite(miss) && std::isfinite(previous_miss) && (miss == 0 || (miss > 0) != (previous_miss > 0)))
      roots.push_back(previous_row + (row - previous_row) * previous_miss / (previous_miss - miss));
    previous_row = row;
    previous_miss = miss;
  }
  return roots;
}

// Newton on the two focal-plane equations in (column, row), numeric derivatives, step halving when the
// residual grows.
ProjectionReport PlatformSensor::solve(const Eigen::Vector3d& x_world, int array, Eigen::Vector2d pixel) const {
  ProjectionReport report;
  const double to_px = 1 / focal_plane_.pitch_mm(array);
  auto r = residual(x_world, array, pixel);
  if (!r.valid) return report;
  for (int iteration = 1; iteration <= kMaxNewtonIterations; ++iteration) {
    report.iterations = iteration;
    Eigen::Matrix2d jacobian;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step[k] = kDerivativeStepPx;
      const auto plus = residual(x_world, array, pixel + step), minus = residual(x_world, array, pixel - step);
      if (!plus.valid || !minus.valid) return report;
      jacobian.col(k) = (plus.mm - minus.mm) / (2 * kDerivativeStepPx);
    }
    if (!(std::abs(jacobian.determinant()) > 0)) {
      report.status = ProjectionReport::Status::NoConvergence;
      return report;
    }
    Eigen::Vector2d delta = -jacobian.lu().solve(r.mm);
    Residual next;
    for (int halving = 0; halving < 20; ++halving, delta /= 2) {
      next = residual(x_world, array, pixel + delta);
      if (next.valid && next.mm.norm() <= r.mm.norm() * (1 + 1e-12) + 1e-15) break;
    }
    if (!next.valid) return report;
    pixel += delta;
    r = next;
    if (delta.lpNorm<Eigen::Infinity>() < kStepTolerancePx) break;
  }
  report.pixel = pixel;
  report.residual_px = r.mm.norm() * to_px;
  report.status = report.residual_px < kResidualTolerancePx ? ProjectionReport::Status::Imaged
                                                            : ProjectionReport::Status::NoConvergence;
  return report;
}

ProjectionReport PlatformSensor::project_report(const Eigen::Vector3d& x_world) const {
  std::vector<std::pair<ProjectionReport, double>> found;  // with how far inside its array's ends it lies
  ProjectionReport failure;
  auto consider = [&](const ProjectionReport& r, int array) {
    if (r.status != ProjectionReport::Status::Imaged) {
      if (r.status == ProjectionReport::Status::NoConvergence) failure = r;
      return;
    }
    const auto point = focal_plane_.detector_point(r.pixel);
    if (!point || point->array != array || !(r.pixel.y() >= 0 && r.pixel.y() < lines_)) return;
    double inside = std::min(r.pixel.y(), lines_ - r.pixel.y());
    if (array >= 0) {
      const auto& a = focal_plane_.arrays()[std::size_t(array)];
      inside = std::min(r.pixel.x() - a.first_column, a.first_column + a.detectors - r.pixel.x());
    }
    for (const auto& [other, depth] : found)
      if ((other.pixel - r.pixel).norm() < 1e-6) return;  // the same solution from another start
    found.emplace_back(r, inside);
  };
  if (focal_plane_.layout() == camera::FocalPlane::Layout::Area) {
    const auto pose = scene_from_sensor(time_of_row(0.5 * lines_));
    const auto q = pose ? ideal_image(focal_plane_, *pose, x_world) : std::nullopt;
    if (q) consider(solve(x_world, -1, focal_plane_.nominal_pixel(-1, *q)), -1);
  } else {
    for (int k = 0; k < int(focal_plane_.arrays().size()); ++k)
      for (const double row : along_track_roots(x_world, k)) {
        const auto pose = scene_from_sensor(time_of_row(row));
        const auto q = pose ? ideal_image(focal_plane_, *pose, x_world) : std::nullopt;
        if (q) consider(solve(x_world, k, {focal_plane_.nominal_pixel(k, *q).x(), row}), k);
      }
  }
  if (found.empty()) return failure;
  // Overlapping arrays both see a point near their ends: the one it is deeper inside images it. One array that
  // sees it at two times is ambiguous.
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  ProjectionReport best = found.front().first;
  for (std::size_t i = 1; i < found.size(); ++i)
    if (focal_plane_.detector_point(found[i].first.pixel)->array == focal_plane_.detector_point(best.pixel)->array) {
      best.status = ProjectionReport::Status::NotUnique;
      break;
    }
  return best;
}

ProjectionReport PlatformSensor::project_report_near(const Eigen::Vector3d& x_world, const Eigen::Vector2d& guess) const {
  const Eigen::Vector2d inside(std::clamp(guess.x(), 0.0, std::nextafter(double(width()), 0.0)),
                               std::clamp(guess.y(), 0.0, std::nextafter(double(lines_), 0.0)));
  if (const auto point = focal_plane_.detector_point(inside)) {
    const auto r = solve(x_world, point->array, inside);
    if (r.status == ProjectionReport::Status::Imaged && r.pixel.y() >= 0 && r.pixel.y() < lines_)
      if (const auto at = focal_plane_.detector_point(r.pixel); at && at->array == point->array) return r;
  }
  return project_report(x_world);
}

std::optional<Eigen::Vector2d> PlatformSensor::project(const Eigen::Vector3d& x_world) const {
  const auto r = project_report(x_world);
  if (r.status != ProjectionReport::Status::Imaged) return std::nullopt;
  return r.pixel;
}

std::optional<Eigen::Vector2d> PlatformSensor::project_near(const Eigen::Vector3d& x_world,
                                                           const Eigen::Vector2d& guess) const {
  const auto r = project_report_near(x_world, guess);
  if (r.status != ProjectionReport::Status::Imaged) return std::nullopt;
  return r.pixel;
}

std::optional<double> time_seeing(const camera::FocalPlane& fp, const platform::Trajectory& trajectory,
                                  const Rigid3& scene_from_platform, const Eigen::Vector3d& x_world, double t_lo,
                                  double t_hi) {
  const double line_y = fp.layout() == camera::FocalPlane::Layout::Area
                            ? fp.principal_point_mm().y()
                            : fp.arrays().front().centre_mm.y();
  auto miss = [&](double t) {
    const auto pose = sensor_pose(fp, trajectory, scene_from_platform, t);
    const auto q = pose ? ideal_image(fp, *pose, x_world) : std::nullopt;
    return q ? q->y() - line_y : NAN;
  };
  constexpr int kSamples = 4096;
  double best = NAN, best_x = INFINITY;
  double previous = miss(t_lo);
  for (int k = 1; k <= kSamples; ++k) {
    const double t0 = t_lo + (t_hi - t_lo) * (k - 1) / kSamples, t1 = t_lo + (t_hi - t_lo) * k / kSamples;
    const double m1 = miss(t1);
    if (std::isfinite(previous) && std::isfinite(m1) && (previous > 0) != (m1 > 0)) {
      double a = t0, b = t1, ma = previous;
      for (int i = 0; i < 200 && b - a > 1e-12 * std::max(1.0, std::abs(a)); ++i) {
        const double mid = 0.5 * (a + b), mm = miss(mid);
        if (!std::isfinite(mm)) break;
        if ((mm > 0) == (ma > 0)) a = mid, ma = mm;
        else b = mid;
      }
      const double t = 0.5 * (a + b);
      const auto pose = sensor_pose(fp, trajectory, scene_from_platform, t);
      const auto q = pose ? ideal_image(fp, *pose, x_world) : std::nullopt;
      if (q && std::abs(q->x() - fp.principal_point_mm().x()) < best_x) {
        best_x = std::abs(q->x() - fp.principal_point_mm().x());
        best = t;
      }
    }
    previous = m1;
  }
  if (!std::isfinite(best)) return std::nullopt;
  return best;
}

}  // namespace umbra::sensor
