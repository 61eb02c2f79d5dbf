#include "calibration/frame_sensor.hpp"

#include <cmath>

#include "camera/focal_plane.hpp"
#include "core/error.hpp"
#include "sensor/view_sensor.hpp"

namespace umbra::calibration {

using nlohmann::json;

json FrameSensorFit::report() const {
  return {{"nodes", {nodes_x, nodes_y}}, {"max_error_px", max_error_px}, {"rms_error_px", rms_error_px},
          {"sensor", sensor}, {"platform", platform}};
}

io::View FrameSensorFit::view(const std::string& name, const std::string& image) const {
  const json camera = {{"model", "SENSOR"}, {"sensor", sensor}, {"platform", platform}, {"start_time_s", 0.0}};
  return io::view_from_json({{"name", name}, {"image", image}, {"camera", camera}}, "frame sensor of " + name);
}

FrameSensorFit frame_sensor_from_camera(const camera::Camera& cam, const Rigid3& cam_from_world, double pitch_um,
                                        int nodes) {
  if (!(pitch_um > 0) || nodes < 4) throw Error("frame sensor: the pitch must be positive and the grid 4 nodes or more");
  const double pitch = pitch_um * 1e-3, w = cam.width(), h = cam.height();
  const auto centre_ray = cam.ray({0.5 * w, 0.5 * h});
  const auto side_ray = cam.ray({0.5 * w + 1, 0.5 * h});
  if (!centre_ray || !side_ray) throw Error("frame sensor: the camera has no ray at its centre");
  // The focal length that gives the centre's pixel angle; the principal point where the optical axis lands.
  const double angle = std::atan2(centre_ray->cross(*side_ray).norm(), centre_ray->dot(*side_ray));
  const double focal = pitch / std::tan(angle);
  const auto axis = cam.project({0, 0, 1});
  if (!axis) throw Error("frame sensor: the camera does not see along its axis");
  const Eigen::Vector2d pp = (*axis - 0.5 * Eigen::Vector2d(w, h)) * pitch;
  // Grid over the detector and one node beyond: Δ = ideal - detector point, from the camera's rays.
  const double step = w * pitch / (nodes - 1);
  const int nx = nodes + 2, ny = int(std::ceil(h * pitch / step)) + 3;
  const double x0 = -0.5 * w * pitch - step, y0 = -0.5 * h * pitch - step;
  std::vector<double> dx, dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Eigen::Vector2d p(x0 + i * step, y0 + j * step);
      const auto d = cam.ray(p / pitch + 0.5 * Eigen::Vector2d(w, h));
      if (!d || !(d->z() > 0)) throw Error("frame sensor: the camera has no perspective ray at a grid node");
      const Eigen::Vector2d ideal = pp + focal * Eigen::Vector2d(d->x() / d->z(), d->y() / d->z());
      dx.push_back((ideal.x() - p.x()) * 1e3);
      dy.push_back((ideal.y() - p.y()) * 1e3);
    }
  FrameSensorFit fit;
  fit.nodes_x = nx;
  fit.nodes_y = ny;
  fit.sensor = {{"type", "frame"},
                {"about", std::string("the ") + cam.info().name + " camera as a frame sensor (umbra-fit-sensor)"},
                {"focal_length_mm", focal},
                {"principal_point_mm", {pp.x(), pp.y()}},
                {"detector", {{"columns", cam.width()}, {"rows", cam.height()}, {"pitch_um", pitch_um}}},
                {"lens", {{"grid", {{"x0_mm", x0}, {"y0_mm", y0}, {"step_mm", step}, {"nx", nx}, {"ny", ny},
                                    {"dx_um", dx}, {"dy_um", dy}}}}}};
  // A platform that stands still where the camera is, turned as it is.
  const Rigid3 world_from_cam = cam_from_world.inverse();
  const Eigen::Quaterniond body_from_sensor = camera::FocalPlane::from_json(fit.sensor, "frame sensor").body_from_sensor();
  const Eigen::Quaterniond attitude = (world_from_cam.rotation * body_from_sensor.conjugate()).normalized();
  const auto& c = world_from_cam.translation;
  const json sample_a = {{"t", -1.0}, {"position", {c.x(), c.y(), c.z()}},
                         {"attitude", {attitude.w(), attitude.x(), attitude.y(), attitude.z()}}};
  json sample_b = sample_a;
  sample_b["t"] = 1.0;
  fit.platform = {{"type", "samples"}, {"coordinates", "scene"}, {"interpolation_order", 2},
                  {"samples", {sample_a, sample_b}}};
  // The error of the grid: the sensor's rays against the camera's.
  const auto sensor = sensor::make_sensor(fit.view("check", ""), std::nullopt);
  const Eigen::Matrix3d world_from_cam_r = world_from_cam.rotation.toRotationMatrix();
  double sum = 0;
  std::size_t n = 0;
  for (int y = 0; y < cam.height(); y += 4)
    for (int x = 0; x < cam.width(); x += 4) {
      const Eigen::Vector2d pixel(x + 0.5, y + 0.5);
      const auto a = cam.ray(pixel);
      const auto b = sensor->ray(pixel);
      if (!a || !b) continue;
      const Eigen::Vector3d da = world_from_cam_r * a->normalized();
      const double e = std::atan2(da.cross(b->direction).norm(), da.dot(b->direction)) / angle;
      fit.max_error_px = std::max(fit.max_error_px, e);
      sum += e * e;
      ++n;
    }
  fit.rms_error_px = n ? std::sqrt(sum / double(n)) : NAN;
  return fit;
}

}  // namespace umbra::calibration
