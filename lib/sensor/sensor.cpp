#include "sensor/sensor.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace umbra::sensor {

std::optional<SightLine> Sensor::sight(const Eigen::Vector3d& x_world, const Eigen::Vector2d& pixel) const {
  const auto r = ray(pixel);
  if (!r) return std::nullopt;
  return SightLine{-r->direction, (x_world - r->origin).dot(r->direction)};
}

Eigen::Matrix2d Sensor::footprint_on_plane(const Eigen::Vector2d& pixel, const Eigen::Vector3d& x, const Eigen::Vector3d&,
                                           const Eigen::Vector3d& u, const Eigen::Vector3d& v, double range) const {
  const Eigen::Matrix2d j = projection_on_plane(*this, x, pixel, u, v, range);
  if (!j.allFinite() || !(std::abs(j.determinant()) > 1e-12 * j.squaredNorm())) return Eigen::Matrix2d::Constant(NAN);
  return j.inverse();
}

Eigen::Matrix2d Sensor::footprint_from_rays(const Eigen::Vector2d& pixel, const Eigen::Vector3d& x,
                                            const Eigen::Vector3d& normal, const Eigen::Vector3d& u,
                                            const Eigen::Vector3d& v) const {
  constexpr double step = 0.25;  // pixels: the footprint is smooth over a pixel
  Eigen::Matrix2d f = Eigen::Matrix2d::Constant(NAN);
  for (int k = 0; k < 2; ++k) {
    const auto beside = ray(pixel + step * Eigen::Vector2d::Unit(k));
    const auto hit = beside ? on_plane(*beside, x, normal) : std::nullopt;
    if (!hit) return Eigen::Matrix2d::Constant(NAN);
    const Eigen::Vector3d moved = *hit - x;
    f(0, k) = moved.dot(u) / step;
    f(1, k) = moved.dot(v) / step;
  }
  return f;
}

std::optional<Eigen::Vector3d> Sensor::on_plane(const WorldRay& ray, const Eigen::Vector3d& x, const Eigen::Vector3d& normal) {
  const double along = ray.direction.dot(normal);
  if (!(std::abs(along) > 1e-12)) return std::nullopt;
  return ray.origin + ((x - ray.origin).dot(normal) / along) * ray.direction;
}

Eigen::Matrix2d projection_on_plane(const Sensor& sensor, const Eigen::Vector3d& x, const Eigen::Vector2d& pixel,
                                    const Eigen::Vector3d& u, const Eigen::Vector3d& v, double range) {
  // A step of 1e-3 of the range: small against the scene, large against float noise.
  const double step = 1e-3 * std::max(std::abs(range), 1e-9);
  Eigen::Matrix2d j = Eigen::Matrix2d::Constant(NAN);
  const auto along_u = sensor.project_near(x + step * u, pixel);
  const auto along_v = sensor.project_near(x + step * v, pixel);
  if (!along_u || !along_v) return j;
  j.col(0) = (*along_u - pixel) / step;
  j.col(1) = (*along_v - pixel) / step;
  return j;
}

std::optional<FrontView> Sensor::front_view(const Eigen::Vector3d& x_world, const Eigen::Vector3d& normal) const {
  const auto p = project(x_world);
  if (!p) return std::nullopt;
  const auto line = sight(x_world, *p);
  if (!line || !(normal.dot(line->toward_sensor) > 0)) return std::nullopt;
  return FrontView{*p, *line};
}

void Sensor::rays(const Eigen::Vector2d* pixels, const bool* wanted, int n, std::optional<WorldRay>* out) const {
  for (int i = 0; i < n; ++i) out[i] = wanted[i] ? ray(pixels[i]) : std::nullopt;
}

void Sensor::front_views(const Eigen::Vector3d* x_world, const Eigen::Vector3d* normal, const bool* wanted, int n,
                         std::optional<FrontView>* out) const {
  for (int i = 0; i < n; ++i) out[i] = wanted[i] ? front_view(x_world[i], normal[i]) : std::nullopt;
}

CentralSensor::CentralSensor(camera::Camera camera, const Rigid3& cam_from_world)
    : camera_(std::move(camera)), cam_from_world_(cam_from_world) {
  const Rigid3 world_from_cam = cam_from_world.inverse();
  cam_from_world_rotation_ = cam_from_world.rotation.toRotationMatrix();
  world_from_cam_rotation_ = world_from_cam.rotation.toRotationMatrix();
  centre_ = world_from_cam.translation;
}

// The bodies of ray() and front_view(), inlined into their one-packet forms: one virtual call a packet.
[[gnu::always_inline]] inline std::optional<WorldRay> CentralSensor::ray_of(const Eigen::Vector2d& pixel) const {
  const auto direction = camera_.ray(pixel);
  if (!direction) return std::nullopt;
  return WorldRay{centre_, world_from_cam_rotation_ * *direction};
}

[[gnu::always_inline]] inline std::optional<FrontView> CentralSensor::front_view_of(const Eigen::Vector3d& x_world,
                                                                                   const Eigen::Vector3d& normal) const {
  const Eigen::Vector3d back = centre_ - x_world;
  const double range = back.norm();
  if (!(range > 0)) return std::nullopt;
  const Eigen::Vector3d toward = back / range;
  if (!(normal.dot(toward) > 0)) return std::nullopt;
  const auto p = camera_.project(in_camera(x_world));
  if (!p) return std::nullopt;
  return FrontView{*p, SightLine{toward, range}};
}

std::optional<WorldRay> CentralSensor::ray(const Eigen::Vector2d& pixel) const { return ray_of(pixel); }

void CentralSensor::rays(const Eigen::Vector2d* pixels, const bool* wanted, int n, std::optional<WorldRay>* out) const {
  for (int i = 0; i < n; ++i) {
    if (wanted[i]) out[i] = ray_of(pixels[i]);
    else out[i].reset();
  }
}

std::optional<Eigen::Vector2d> CentralSensor::project(const Eigen::Vector3d& x_world) const {
  return camera_.project(in_camera(x_world));
}

std::optional<double> CentralSensor::axial_depth(const WorldRay& ray, double range) const {
  return range * (world_from_cam_rotation_.transpose() * ray.direction).z();
}

std::optional<SightLine> CentralSensor::sight(const Eigen::Vector3d& x_world, const Eigen::Vector2d&) const {
  const Eigen::Vector3d back = centre_ - x_world;
  const double range = back.norm();
  if (!(range > 0)) return std::nullopt;
  return SightLine{back / range, range};
}

std::optional<FrontView> CentralSensor::front_view(const Eigen::Vector3d& x_world, const Eigen::Vector3d& normal) const {
  return front_view_of(x_world, normal);
}

void CentralSensor::front_views(const Eigen::Vector3d* x_world, const Eigen::Vector3d* normal, const bool* wanted,
                                int n, std::optional<FrontView>* out) const {
  for (int i = 0; i < n; ++i) {
    if (wanted[i]) out[i] = front_view_of(x_world[i], normal[i]);
    else out[i].reset();
  }
}

RpcSensor::RpcSensor(camera::RpcCamera rpc, geo::Frame frame, Eigen::Vector2d image_shift)
    : rpc_(std::move(rpc)), frame_(std::move(frame)), image_shift_(image_shift) {
  if (!frame_.georeferenced() || !frame_.cartesian())
    throw Error("RPC sensor: the scene's frame must be a georeferenced Cartesian frame (enu or ecef); convert UTM or "
                "other data with umbra-georef");
  start_.step = std::max(16, (std::max(rpc_.width(), rpc_.height()) + 127) / 128);
  start_.columns = rpc_.width() / start_.step + 2;
  start_.rows = rpc_.height() / start_.step + 2;
  const Eigen::Vector2d nowhere(NAN, NAN);
  for (int j = 0; j < start_.rows; ++j)
    for (int i = 0; i < start_.columns; ++i) {
      const Eigen::Vector2d at(i * start_.step, j * start_.step);
      const auto top = rpc_.localize(at, rpc_.max_height()), bottom = rpc_.localize(at, rpc_.min_height());
      start_.top.push_back(top ? Eigen::Vector2d(top->ground.lon_deg, top->ground.lat_deg) : nowhere);
      start_.bottom.push_back(bottom ? Eigen::Vector2d(bottom->ground.lon_deg, bottom->ground.lat_deg) : nowhere);
    }
}

std::optional<Eigen::Vector2d> RpcSensor::start_at(const std::vector<Eigen::Vector2d>& nodes,
                                                   const Eigen::Vector2d& at) const {
  const double u = at.x() / start_.step, v = at.y() / start_.step;
  if (!(u >= 0 && v >= 0 && u < start_.columns - 1 && v < start_.rows - 1)) return std::nullopt;
  const int i = int(u), j = int(v);
  const double fu = u - i, fv = v - j;
  const auto node = [&](int di, int dj) { return nodes[std::size_t(j + dj) * start_.columns + std::size_t(i + di)]; };
  const Eigen::Vector2d start = (1 - fv) * ((1 - fu) * node(0, 0) + fu * node(1, 0)) + fv * ((1 - fu) * node(0, 1) + fu * node(1, 1));
  if (!start.allFinite()) return std::nullopt;
  return start;
}

std::optional<WorldRay> RpcSensor::ray(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d at = pixel - image_shift_;
  const auto top_start = start_at(start_.top, at), bottom_start = start_at(start_.bottom, at);
  constexpr int kMostIterations = 30;  // localize()'s own
  constexpr double kTolerancePx = 1e-9;
  const auto top = top_start ? rpc_.localize_from(*top_start, at, rpc_.max_height(), kMostIterations, kTolerancePx, false)
                             : rpc_.localize(at, rpc_.max_height());
  const auto bottom = bottom_start
                          ? rpc_.localize_from(*bottom_start, at, rpc_.min_height(), kMostIterations, kTolerancePx, false)
                          : rpc_.localize(at, rpc_.min_height());
  if (!top || !bottom) return std::nullopt;
  const Eigen::Vector3d a = frame_.local_from_geodetic({top->ground.lat_deg, top->ground.lon_deg, top->ground.height_m});
  const Eigen::Vector3d b =
      frame_.local_from_geodetic({bottom->ground.lat_deg, bottom->ground.lon_deg, bottom->ground.height_m});
  const Eigen::Vector3d d = b - a;
  if (!(d.norm() > 0)) return std::nullopt;
  return WorldRay{a, d.normalized()};
}

std::optional<Eigen::Vector2d> RpcSensor::project(const Eigen::Vector3d& x_world) const {
  const geo::Geodetic g = frame_.geodetic_from_local(x_world);
  const auto p = rpc_.project({g.lon_deg, g.lat_deg, g.h_m});
  if (!p || p->validity != camera::RpcValidity::Inside) return std::nullopt;
  return Eigen::Vector2d(p->pixel + image_shift_);
}

OrthoSensor::OrthoSensor(geo::MapGrid grid, geo::Frame frame, double top_m, double bottom_m)
    : grid_(grid), frame_(std::move(frame)), top_(top_m), bottom_(bottom_m) {
  if (!frame_.georeferenced() || !frame_.cartesian())
    throw Error("ortho camera: the scene's frame must be a georeferenced Cartesian frame (enu or ecef)");
  if (!(top_m > bottom_m)) throw Error("ortho camera: the top height must lie above the bottom height");
  if (grid.width <= 0 || grid.height <= 0 || !(grid.cell > 0)) throw Error("ortho camera: empty grid");
}

std::optional<WorldRay> OrthoSensor::ray(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d xy(grid_.x0 + pixel.x() * grid_.cell, grid_.y0 - pixel.y() * grid_.cell);
  const Eigen::Vector3d a = frame_.local_from_geodetic(grid_.crs.to_geodetic(xy, top_));
  const Eigen::Vector3d b = frame_.local_from_geodetic(grid_.crs.to_geodetic(xy, bottom_));
  return WorldRay{a, (b - a).normalized()};
}

std::optional<Eigen::Vector2d> OrthoSensor::project(const Eigen::Vector3d& x_world) const {
  const Eigen::Vector2d xy = grid_.crs.from_geodetic(frame_.geodetic_from_local(x_world));
  return Eigen::Vector2d((xy.x() - grid_.x0) / grid_.cell, (grid_.y0 - xy.y()) / grid_.cell);
}

Triangulated triangulate(const std::vector<WorldRay>& rays) {
  if (rays.size() < 2) throw Error("triangulation: a point needs rays from at least two views");
  // Minimise sum |(I - d dᵀ)(x - o)|²: the normal equations sum (I - d dᵀ) x = sum (I - d dᵀ) o.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double widest = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3d d = rays[i].direction.normalized();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    normal += p;
    rhs += p * rays[i].origin;
    for (std::size_t j = 0; j < i; ++j)
      widest = std::max(widest, std::acos(std::clamp(d.dot(rays[j].direction.normalized()), -1.0, 1.0)));
  }
  if (widest < 1e-3)
    throw Error("triangulation: the rays are nearly parallel (" + std::to_string(widest * 180 / M_PI) +
                " degrees apart): pick the point in views further apart");
  Triangulated out;
  out.point = normal.ldlt().solve(rhs);
  double sum = 0;
  for (const auto& r : rays) {
    const Eigen::Vector3d d = r.direction.normalized(), v = out.point - r.origin;
    sum += (v - d * d.dot(v)).squaredNorm();
  }
  out.rms_distance = std::sqrt(sum / double(rays.size()));
  out.max_angle_deg = widest * 180 / M_PI;
  return out;
}

}  // namespace umbra::sensor
